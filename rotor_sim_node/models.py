"""The one registry of the simulator models behind one streaming interface (no rclpy).

Every model offers ``advance(n_samples) -> SimChunk``, ``update(**flat)`` (continue from
the current state), ``reset(state=None)``, ``state``, ``sample_index`` and ``params`` (with
``to_json()``); :class:`ModelKind` names them and :func:`model_info` returns the
:class:`ModelInfo` entry of one (presets, channels, flat parameter keys, base parameters,
construction). :func:`create_model` builds one from a preset plus flat parameter overrides
(the node, ``rotorcm simulate``), :func:`model_param_specs` describes the flat parameters
(unit, range) for the node's parameter declarations and the CLI help; the study engine
(:mod:`rotorcm.apps.study`) uses the same entries.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.chunk import SimChunk, chunk_to_records
from rotor_sim_node.params import SimParams, bearing_specs
from rotorcm.errors import ParameterError
from rotorcm.paramspec import ParamSpec, specs_from_dataclass
from rotorcm.signals import ShaftReference, VibrationBlock

__all__ = ["ModelInfo", "ModelKind", "create_model", "model_info", "model_param_specs",
           "to_records"]


class ModelKind(enum.Enum):
    """Simulator models."""

    #: three-mass rotor on two Hertz ball bearings (docs/model.md §1–2)
    BALL_BEARING = "ball_bearing"
    #: rigid rotor in a self-acting gas journal bearing on an elastomer ring (docs/model.md §6)
    GAS_JOURNAL = "gas_journal"


def _kind(kind: str | ModelKind) -> ModelKind:
    try:
        return ModelKind(kind)
    except ValueError:
        raise ParameterError("model", kind, "one of " + ", ".join(k.value for k in ModelKind)) \
            from None


@dataclass(frozen=True)
class ModelInfo:
    """What the applications need to know about one simulator model (its registry entry).

    Attributes
    ----------
    kind : ModelKind
    presets : tuple of str
        Valid preset names (``("default",)`` for the gas model, which has no presets).
    channels : tuple of str
        Displacement channels, in state order (the state is ``[q, q̇]``).
    """

    kind: ModelKind
    presets: tuple[str, ...]
    channels: tuple[str, ...]

    # ---- parameters ------------------------------------------------------------------------
    def param_keys(self) -> tuple[str, ...]:
        """Valid flat parameter keys (sorted)."""
        if self.kind is ModelKind.BALL_BEARING:
            from rotor_sim_node.params import param_keys

            return tuple(param_keys())
        from rotor_sim_node.gas_journal.params import GasJournalParams

        return tuple(sorted(f.name for f in dataclasses.fields(GasJournalParams)))

    def base_params(self, preset: str, fixed: dict[str, Any]) -> Any:
        """Parameter set of ``preset`` with the ``fixed`` flat values.

        Raises
        ------
        ParameterError
            Unknown key or invalid value in ``fixed``, unknown preset.
        """
        if self.kind is ModelKind.BALL_BEARING:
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
        if self.kind is ModelKind.BALL_BEARING:
            return float(params.speed.shaft_speed_hz)
        return float(params.shaft_hz)

    def has_unbalance(self, params: Any) -> bool:
        """True when an unbalance imposes the shaft period (docs/model.md §5 section choice)."""
        if self.kind is ModelKind.BALL_BEARING:
            return bool(params.unbalance.eccentricity_m > 0.0)
        return bool(params.unbalance_m > 0.0)

    def noise_seed_key(self) -> str | None:
        """Flat key of the model's random-number seed (None: the model has no noise)."""
        return "noise_seed" if self.kind is ModelKind.BALL_BEARING else None

    def bearing(self, params: Any) -> Any:
        """Rolling-bearing geometry for the analyzer's diagnosis (None for the gas model)."""
        return params.bearing if self.kind is ModelKind.BALL_BEARING else None

    # ---- simulation ------------------------------------------------------------------------
    def samples_per_revolution(self, params: Any, requested: int) -> int:
        """Samples per revolution actually produced for a requested value.

        The gas model outputs one sample per time step or every d-th step, so the request is
        honoured only when it divides ``steps_per_revolution``; otherwise every step is output.
        """
        if self.kind is ModelKind.BALL_BEARING:
            return requested
        spr = params.steps_per_revolution
        return requested if spr % requested == 0 else spr

    def build(self, params: Any, *, sample_rate_hz: float | None,
              with_acceleration: bool = False) -> Any:
        """Streaming model on ``params`` at ``sample_rate_hz`` (Hz), from static equilibrium.

        ``sample_rate_hz`` None (gas model only) selects the model's step rate.

        Raises
        ------
        RotorcmError
            Invalid parameters or rate, no static equilibrium, film failure (subclasses).
        """
        if self.kind is ModelKind.BALL_BEARING:
            if not sample_rate_hz:
                raise ParameterError("sample_rate_hz", sample_rate_hz,
                                     "> 0 for the ball_bearing model")
            return BallBearingRotor(params, sample_rate_hz=sample_rate_hz,
                                    with_acceleration=with_acceleration)
        from rotor_sim_node.gas_journal.model import GasJournalModel

        return GasJournalModel(params, sample_rate_hz=sample_rate_hz,
                               with_acceleration=with_acceleration)

    def create(self, params: Any, samples_per_revolution: int,
               state: np.ndarray | None = None) -> Any:
        """Streaming model at ``samples_per_revolution · f_s``, from ``state`` or equilibrium.

        Raises
        ------
        RotorcmError
            Invalid parameters, no static equilibrium, film failure (subclasses).
        """
        fs = self.samples_per_revolution(params, samples_per_revolution) * self.shaft_hz(params)
        model = self.build(params, sample_rate_hz=fs)
        if state is not None and np.asarray(state).size == model.state.size:
            model.reset(state=state)
        return model


def model_info(kind: str | ModelKind) -> ModelInfo:
    """Registry entry of ``kind``.

    Raises
    ------
    ParameterError
        Unknown model name.
    """
    k = _kind(kind)
    if k is ModelKind.BALL_BEARING:
        from rotor_sim_node.ball_rotor import CHANNEL_NAMES
        from rotorcm.bearings import available_presets

        return ModelInfo(k, tuple(available_presets()), tuple(CHANNEL_NAMES))
    from rotor_sim_node.gas_journal.model import CHANNEL_NAMES as GAS_CHANNELS

    return ModelInfo(k, ("default",), tuple(GAS_CHANNELS))


def model_param_specs(kind: str | ModelKind = ModelKind.BALL_BEARING,
                      preset: str = "jis6306") -> list[ParamSpec]:
    """Flat parameters of a model with the preset's values as defaults.

    The gas journal model has no bearing preset (its geometry is in its own parameters).
    """
    if _kind(kind) is ModelKind.GAS_JOURNAL:
        from rotor_sim_node.gas_journal import param_specs

        return [s for s in param_specs() if s.name != "model"]
    params = SimParams.from_preset(preset)
    specs: list[ParamSpec] = []
    for f in dataclasses.fields(params):
        group = getattr(params, f.name)
        if dataclasses.is_dataclass(group) and f.name != "bearing":
            specs.extend(specs_from_dataclass(type(group), group))
    specs.extend(bearing_specs(params.bearing))
    return specs


def create_model(kind: str | ModelKind, *, preset: str, sample_rate_hz: float,
                 overrides: dict[str, Any] | None = None, with_acceleration: bool = False,
                 ) -> Any:
    """Model of ``kind`` from ``preset`` with flat ``overrides`` (raises ParameterError).

    ``sample_rate_hz`` 0 selects the model's native rate (the gas model's step rate; an
    explicit rate must divide it).

    Raises
    ------
    ParameterError
        Unknown key or invalid value in ``overrides``, or no positive ``sample_rate_hz`` for the
        ball-bearing model.
    """
    info = model_info(kind)
    if info.kind is ModelKind.BALL_BEARING and not sample_rate_hz:
        raise ParameterError("sample_rate_hz", sample_rate_hz, "> 0 for the ball_bearing model")
    return info.build(info.base_params(preset, overrides or {}),
                      sample_rate_hz=sample_rate_hz or None, with_acceleration=with_acceleration)


def to_records(chunk: SimChunk, *, start_ns: int, frame_id: str, index_offset: int = 0,
               ) -> tuple[VibrationBlock, VibrationBlock, ShaftReference]:
    """Displacement, velocity and shaft records of a chunk, shifted by ``index_offset`` samples.

    The offset keeps the published sample index (and stamps) contiguous across a model reset.
    """
    if index_offset:
        chunk = dataclasses.replace(chunk,
                                    first_sample_index=chunk.first_sample_index + index_offset,
                                    keyphasor_s=chunk.keyphasor_s
                                    + index_offset / chunk.sample_rate_hz)
    return chunk_to_records(chunk, start_ns=start_ns, frame_id=frame_id)
