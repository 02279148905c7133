"""rotorcm.apps.study.models: a study's models are the one registry of rotor_sim_node.models."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.models import ModelInfo, ModelKind, model_info
from rotorcm.apps.study.models import FAILURE_ERRORS, ModelAdapter, StudyModel, adapter
from rotorcm.errors import ParameterError, RotorcmError


def test_the_study_uses_the_same_registry():
    assert StudyModel is ModelKind and ModelAdapter is ModelInfo
    assert adapter("gas_journal") == model_info("gas_journal")
    assert adapter(StudyModel.BALL_BEARING) == model_info(ModelKind.BALL_BEARING)


def test_unknown_models_are_named_with_the_choices():
    with pytest.raises(ParameterError, match="one of ball_bearing, gas_journal"):
        adapter("magnetic")


def test_a_point_fails_alone_on_model_and_numeric_errors():
    assert {RotorcmError, FloatingPointError, np.linalg.LinAlgError} == set(FAILURE_ERRORS)
