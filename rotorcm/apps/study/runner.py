"""Run a study: tasks of the study file on the engine, parts written as tasks finish.

:func:`run_study` is what ``rotorcm study run`` does: open (or, with ``resume``, continue)
the results dataset, submit every task without a part file, write each task's rows when it
arrives, show a progress bar (points done / total, rate, ETA) on stderr and print a summary.
"""

from __future__ import annotations

import collections
import functools
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotorcm.apps.study.engine import ExecutorOptions, RunStats, make_progress, run_groups
from rotorcm.apps.study.evaluate import evaluate_point
from rotorcm.apps.study.models import warm_up
from rotorcm.apps.study.spec import StudySpec
from rotorcm.apps.study.store import ResultStore

__all__ = ["StudySummary", "run_study"]


@dataclass(frozen=True)
class StudySummary:
    """Outcome of :func:`run_study`.

    Attributes
    ----------
    output : Path
        Results dataset.
    n_points : int
        Points of the study.
    computed : int
        Points computed by this run.
    skipped : int
        Points already present (``resume``).
    failed : int
        Computed points whose simulation failed (rows with ``status == "failed"``).
    motion : dict
        Motion label → count among the computed points.
    stats : RunStats
        Engine statistics (time, workers, executor).
    computed_tasks : tuple of int
        Tasks computed by this run.
    """

    output: Path
    n_points: int
    computed: int
    skipped: int
    failed: int
    motion: dict[str, int]
    stats: RunStats
    computed_tasks: tuple[int, ...] = field(repr=False, default=())

    def text(self) -> str:
        """Human-readable summary (a few lines)."""
        st = self.stats
        rate = f"{st.points_per_min:.1f} points/min" if self.computed else "-"
        per = (f", {st.elapsed_s * st.workers / self.computed:.2f} worker-s/point"
               if self.computed else "")
        mot = ", ".join(f"{k} {v}" for k, v in sorted(self.motion.items()))
        lines = [f"{self.computed} points computed, {self.skipped} already present, "
                 f"{self.failed} failed; {self.n_points} in the study",
                 f"{st.elapsed_s:.1f} s on {st.workers} worker(s) ({st.executor}; start-up "
                 f"{st.startup_s:.1f} s): {rate}{per}"]
        if mot:
            lines.append(f"motion: {mot}")
        lines.append(f"results: {self.output}")
        return "\n".join(lines)


def _evaluate(spec: StudySpec, item: tuple[int, int], carry: Any) -> tuple[dict, Any]:
    task_id, point_id = item
    return evaluate_point(spec, point_id, carry, task_id=task_id)


def run_study(
    spec: StudySpec,
    *,
    options: ExecutorOptions | None = None,
    resume: bool = False,
    progress: bool = True,
    on_task_done: Callable[[int, Any], None] | None = None,
    on_start: Callable[[Any], None] | None = None,
) -> StudySummary:
    """Compute every missing point of ``spec`` and write it to ``spec.output``.

    Parameters
    ----------
    spec : StudySpec
        The study.
    options : ExecutorOptions, optional
        Serial, embedded local cluster (default, one worker per core) or ``scheduler``.
    resume : bool
        Continue an existing dataset of the same study: only tasks without a part file are
        computed.
    progress : bool
        Progress bar on stderr.
    on_task_done : callable, optional
        ``f(task_id, client)`` after each part is written (client None when serial).
    on_start : callable, optional
        ``f(client)`` when the executor is up.

    Returns
    -------
    StudySummary

    Raises
    ------
    StudyResultsError
        Results exist without ``resume``, or belong to another study.
    EngineError
        Cluster unreachable or a task failed repeatedly.
    KeyboardInterrupt
        Interrupted: the parts written so far stay; run again with ``resume``.
    """
    opts = options or ExecutorOptions()
    store = ResultStore(spec, resume=resume)
    done = store.done_tasks
    todo = [t for t in range(spec.n_tasks) if t not in done]
    skipped = sum(len(spec.task_points(t)) for t in done)
    groups = [[(t, p) for p in spec.task_points(t)] for t in todo]
    bars: list[Any] = []
    motion: collections.Counter[str] = collections.Counter()
    failed = 0
    computed: list[int] = []
    client_box: list[Any] = [None]

    def started(client: Any) -> None:
        client_box[0] = client
        bars.append(make_progress(spec.n_points, initial=skipped, disable=not progress,
                                  desc=spec.name))
        if on_start is not None:
            on_start(client)

    def write(task_id: int, rows: list[dict]) -> None:
        nonlocal failed
        store.write_task(task_id, rows)
        computed.append(task_id)
        for r in rows:
            failed += r["status"] != "ok"
            if "motion" in r and r["status"] == "ok":
                motion[r["motion"]] += 1
        bars[0].update(len(rows))
        if on_task_done is not None:
            on_task_done(task_id, client_box[0])

    t0 = time.perf_counter()
    try:
        stats = run_groups(groups, functools.partial(_evaluate, spec), ids=todo, options=opts,
                           on_group=write, on_start=started,
                           warmup=functools.partial(warm_up, spec.model),
                           key_prefix=f"rotorcm-study-{spec.digest[:12]}")
    except KeyboardInterrupt:
        for b in bars:
            b.close()
        n_done = skipped + sum(len(spec.task_points(t)) for t in computed)
        print(f"interrupted after {time.perf_counter() - t0:.1f} s: {n_done} of "
              f"{spec.n_points} points in {spec.output}; run again with --resume to compute "
              "the rest", file=sys.stderr)
        raise
    finally:
        for b in bars:
            b.close()
    n_comp = sum(len(spec.task_points(t)) for t in computed)
    return StudySummary(output=spec.output, n_points=spec.n_points, computed=n_comp,
                        skipped=skipped, failed=failed, motion=dict(motion), stats=stats,
                        computed_tasks=tuple(sorted(computed)))
