"""Parameter studies (bifurcation diagrams, stability maps, Monte Carlo) on Dask distributed.

A study file (YAML, :mod:`rotorcm.apps.study.spec`) names the model, preset, fixed and swept
parameters, what to keep per point and the output dataset. :func:`run_study` computes the
points in tasks (continuation along the first axis inside a task) serially, on an embedded
``LocalCluster`` (default) or on an existing Dask scheduler, writing one Parquet part per task
(:mod:`rotorcm.apps.study.store`); :func:`read_results` reads them back and
:func:`plot_results` draws the bifurcation diagram or stability map.

:func:`run_points` is the engine without the study file: any picklable
``evaluate(point, carry) -> (result, carry)`` over a list of points.
"""

from rotorcm.apps.study.engine import EngineError, ExecutorOptions, RunStats, run_groups, run_points
from rotorcm.apps.study.errors import StudyFileError, StudyResultsError
from rotorcm.apps.study.evaluate import TIMING_COLUMNS, evaluate_point, result_schema, run_task
from rotorcm.apps.study.models import StudyModel, warm_up
from rotorcm.apps.study.runner import StudySummary, run_study
from rotorcm.apps.study.spec import StudySpec, load_study, parse_study, study_from_dict
from rotorcm.apps.study.store import ResultStore, read_results, read_study, same_numbers

__all__ = [
    "TIMING_COLUMNS",
    "EngineError",
    "ExecutorOptions",
    "ResultStore",
    "RunStats",
    "StudyFileError",
    "StudyModel",
    "StudyResultsError",
    "StudySpec",
    "StudySummary",
    "evaluate_point",
    "load_study",
    "parse_study",
    "read_results",
    "read_study",
    "result_schema",
    "run_groups",
    "run_points",
    "run_study",
    "run_task",
    "same_numbers",
    "study_from_dict",
    "warm_up",
]
