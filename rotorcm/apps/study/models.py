"""The simulator models a study can sweep, behind one small adapter interface (no rclpy).

A :class:`ModelAdapter` knows, for one :class:`StudyModel`, the valid flat parameter keys,
how to build the base parameter set (preset + fixed values), the output channels and
state layout, and how to construct a streaming model at a given number of samples per
shaft revolution. Both simulators expose ``advance(n) -> SimChunk``, ``reset(state=...)``
and ``state``; the adapters add nothing else.

The ball-bearing rotor is :class:`rotor_sim_node.ball_rotor.BallBearingRotor` on
:class:`rotor_sim_node.params.SimParams`; the gas journal bearing rotor is
:class:`rotor_sim_node.gas_journal.model.GasJournalModel` on
:class:`rotor_sim_node.gas_journal.params.GasJournalParams` (no presets: ``preset: default``).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotorcm.errors import RotorcmError

__all__ = ["FAILURE_ERRORS", "ModelAdapter", "StudyModel", "adapter", "warm_up"]


class StudyModel(enum.Enum):
    """Simulator models available to studies."""

    #: three-mass rotor on two Hertz ball bearings (docs/model.md §1–2)
    BALL_BEARING = "ball_bearing"
    #: rigid rotor half in a gas journal bearing on an elastomer ring (docs/model.md §6)
    GAS_JOURNAL = "gas_journal"


#: errors that make one point fail (recorded in its row) instead of the whole study
FAILURE_ERRORS: tuple[type[BaseException], ...] = (RotorcmError, FloatingPointError,
                                                    np.linalg.LinAlgError)


@dataclass(frozen=True)
class ModelAdapter:
    """What the study engine needs to know about one simulator model.

    Attributes
    ----------
    model : StudyModel
    presets : tuple of str
        Valid preset names.
    channels : tuple of str
        Displacement channels, in state order (the state is ``[q, q̇]``).
    """

    model: StudyModel
    presets: tuple[str, ...]
    channels: tuple[str, ...]

    # ---- parameters ------------------------------------------------------------------------
    def param_keys(self) -> tuple[str, ...]:
        """Valid flat parameter keys (sorted)."""
        if self.model is StudyModel.BALL_BEARING:
            from rotor_sim_node.params import param_keys

            return tuple(param_keys())
        from rotor_sim_node.gas_journal.params import GasJournalParams

        return tuple(sorted(f.name for f in dataclasses.fields(GasJournalParams)))

    def base_params(self, preset: str, fixed: dict[str, Any]) -> Any:
        """Parameter set of ``preset`` with the ``fixed`` flat values (raises ParameterError)."""
        if self.model is StudyModel.BALL_BEARING:
            from rotor_sim_node.params import SimParams

            return SimParams.from_preset(preset, **fixed)
        from rotor_sim_node.gas_journal.params import GasJournalParams

        return GasJournalParams().with_updates(**fixed)

    @staticmethod
    def with_updates(params: Any, values: dict[str, Any]) -> Any:
        """Copy of ``params`` with flat ``values`` (raises ParameterError)."""
        return params.with_updates(**values) if values else params

    def is_integer_key(self, params: Any, key: str) -> bool:
        """True when the flat key holds an integer (not bool) in ``params``."""
        value = params.get_param(key) if hasattr(params, "get_param") else getattr(params, key)
        return isinstance(value, int) and not isinstance(value, bool)

    def is_numeric_key(self, params: Any, key: str) -> bool:
        """True when the flat key holds a real or integer number (not bool, not an enum)."""
        value = params.get_param(key) if hasattr(params, "get_param") else getattr(params, key)
        return isinstance(value, int | float) and not isinstance(value, bool | enum.Enum)

    def shaft_hz(self, params: Any) -> float:
        """Shaft speed (Hz)."""
        if self.model is StudyModel.BALL_BEARING:
            return float(params.speed.shaft_speed_hz)
        return float(params.shaft_hz)

    def has_unbalance(self, params: Any) -> bool:
        """True when an unbalance imposes the shaft period (docs/model.md §5 section choice)."""
        if self.model is StudyModel.BALL_BEARING:
            return params.unbalance.eccentricity_m > 0.0
        return params.unbalance_m > 0.0

    def noise_seed_key(self) -> str | None:
        """Flat key of the model's random-number seed that a study sets per point."""
        return "noise_seed" if self.model is StudyModel.BALL_BEARING else None

    def bearing(self, params: Any) -> Any:
        """Rolling-bearing geometry for the analyzer's diagnosis (None for the gas model)."""
        return params.bearing if self.model is StudyModel.BALL_BEARING else None

    # ---- simulation ------------------------------------------------------------------------
    def samples_per_revolution(self, params: Any, requested: int) -> int:
        """Samples per revolution actually produced for a requested value.

        The gas model outputs one sample per time step or every d-th step, so the request is
        honoured only when it divides ``steps_per_revolution``; otherwise every step is output.
        """
        if self.model is StudyModel.BALL_BEARING:
            return requested
        spr = params.steps_per_revolution
        return requested if spr % requested == 0 else spr

    def create(self, params: Any, samples_per_revolution: int,
               state: np.ndarray | None = None) -> Any:
        """Streaming model at ``samples_per_revolution · f_s``, from ``state`` or equilibrium.

        Raises
        ------
        RotorcmError
            Invalid parameters, no static equilibrium, film failure (subclasses).
        """
        fs = self.samples_per_revolution(params, samples_per_revolution) * self.shaft_hz(params)
        if self.model is StudyModel.BALL_BEARING:
            from rotor_sim_node.ball_rotor import BallBearingRotor

            model: Any = BallBearingRotor(params, sample_rate_hz=fs)
        else:
            from rotor_sim_node.gas_journal.model import GasJournalModel

            model = GasJournalModel(params, sample_rate_hz=fs)
        if state is not None and np.asarray(state).size == model.state.size:
            model.reset(state=state)
        return model


def adapter(model: StudyModel | str) -> ModelAdapter:
    """Adapter of ``model`` (raises ParameterError for an unknown name)."""
    from rotorcm.validation import check_choice

    kind = StudyModel(check_choice("model", model if isinstance(model, str) else model.value,
                                   [m.value for m in StudyModel]))
    if kind is StudyModel.BALL_BEARING:
        from rotor_sim_node.ball_rotor import CHANNEL_NAMES
        from rotorcm.bearings import available_presets

        return ModelAdapter(kind, tuple(available_presets()), tuple(CHANNEL_NAMES))
    from rotor_sim_node.gas_journal.model import CHANNEL_NAMES as GAS_CHANNELS

    return ModelAdapter(kind, ("default",), tuple(GAS_CHANNELS))


def warm_up(model: StudyModel | str) -> float:
    """Compile or load from the numba cache every kernel a study point uses; returns seconds.

    Runs a few revolutions of the model and one motion classification, so the first real
    point of a worker does not pay the compilation. Called once per Dask worker (plugin) and
    once in the client before a local cluster starts (so the workers load the cache).
    """
    import time

    import fault_analyzer_node.analysis  # noqa: F401 - import cost paid here, not per point
    from fault_analyzer_node.motion import classify_motion
    from fault_analyzer_node.peaks import find_peaks
    from fault_analyzer_node.spectra import amplitude_spectrum

    t0 = time.perf_counter()
    ad = adapter(model)
    if ad.model is StudyModel.BALL_BEARING:
        params = ad.base_params("jis6306" if "jis6306" in ad.presets else ad.presets[0], {})
    else:
        params = ad.base_params("default", {"n_theta": 24, "n_eta": 4,
                                            "steps_per_revolution": 40})
    try:
        m = ad.create(params, 16)
        m.advance(16 * 3)
    except FAILURE_ERRORS:  # pragma: no cover - warm-up must never stop a worker
        pass
    phase = np.arange(64) * math.sqrt(2.0)
    classify_motion(np.column_stack([np.cos(phase), np.sin(phase)]))
    find_peaks(amplitude_spectrum(np.sin(phase), 64.0), max_peaks=2)
    return time.perf_counter() - t0
