"""rotorcm.apps.study.errors: study-file errors name the file, the dotted field and the range."""

from __future__ import annotations

from rotorcm.apps.study.errors import StudyFileError, StudyResultsError
from rotorcm.errors import ParameterError, RotorcmError


def test_study_file_error_names_source_field_value_and_range():
    err = StudyFileError("sweep[0].grid.steps", 0, ">= 1", source="s.yaml")
    assert str(err) == "study file s.yaml: invalid field sweep[0].grid.steps=0: allowed >= 1"
    assert (err.field, err.name, err.value, err.allowed, err.source) == (
        "sweep[0].grid.steps", "sweep[0].grid.steps", 0, ">= 1", "s.yaml")
    assert isinstance(err, ParameterError)
    assert str(StudyFileError("model", "x", "ball_bearing")).startswith("study file <study>:")


def test_results_error_is_a_rotorcm_error():
    assert issubclass(StudyResultsError, RotorcmError)
    assert not issubclass(StudyResultsError, ParameterError)
