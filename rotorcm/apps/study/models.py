"""The simulator models a study can sweep: the one model registry of
:mod:`rotor_sim_node.models` (no rclpy).

A :class:`ModelAdapter` (:class:`rotor_sim_node.models.ModelInfo`) knows, for one
:class:`StudyModel` (:class:`rotor_sim_node.models.ModelKind`), the valid flat parameter keys,
how to build the base parameter set (preset + fixed values), the output channels and
state layout, and how to construct a streaming model at a given number of samples per
shaft revolution. Both simulators expose ``advance(n) -> SimChunk``, ``reset(state=...)``
and ``state``; the registry adds nothing else.

The ball-bearing rotor is :class:`rotor_sim_node.ball_rotor.BallBearingRotor` on
:class:`rotor_sim_node.params.SimParams`; the gas journal bearing rotor is
:class:`rotor_sim_node.gas_journal.model.GasJournalModel` on
:class:`rotor_sim_node.gas_journal.params.GasJournalParams` (no presets: ``preset: default``).
"""

from __future__ import annotations

import numpy as np

from rotor_sim_node.models import ModelInfo, ModelKind, model_info
from rotorcm.errors import RotorcmError
from rotorcm.validation import check_choice

__all__ = ["FAILURE_ERRORS", "ModelAdapter", "StudyModel", "adapter"]


#: the simulator models a study can sweep: the registry's :class:`ModelKind`
StudyModel = ModelKind
#: what the study engine needs to know about one model: the registry's :class:`ModelInfo`
ModelAdapter = ModelInfo

#: errors that make one point fail (recorded in its row) instead of the whole study
FAILURE_ERRORS: tuple[type[BaseException], ...] = (RotorcmError, FloatingPointError,
                                                    np.linalg.LinAlgError)


def adapter(model: ModelKind | str) -> ModelInfo:
    """Registry entry of ``model`` (raises ParameterError for an unknown name)."""
    return model_info(ModelKind(check_choice(
        "model", model if isinstance(model, str) else model.value, [m.value for m in ModelKind])))
