"""Registry of the simulator models behind one streaming interface (no rclpy).

Every model offers ``advance(n_samples) -> SimChunk``, ``update(**flat)`` (continue from
the current state), ``reset()``, ``sample_index`` and ``params`` (with ``to_json()``);
:class:`ModelKind` names them, :func:`create_model` builds one from a preset plus flat
parameter overrides, :func:`model_param_specs` describes the flat parameters (unit,
range) for the node's parameter declarations and the CLI help.
"""

from __future__ import annotations

import dataclasses
import enum
from typing import Any

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.chunk import SimChunk, chunk_to_records
from rotor_sim_node.params import SimParams, bearing_specs
from rotorcm.errors import ParameterError
from rotorcm.paramspec import ParamSpec, specs_from_dataclass
from rotorcm.signals import ShaftReference, VibrationBlock

__all__ = ["ModelKind", "create_model", "model_param_specs", "to_records"]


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
    if _kind(kind) is ModelKind.GAS_JOURNAL:
        from rotor_sim_node.gas_journal import GasJournalModel, GasJournalParams

        gas = GasJournalParams().with_updates(**(overrides or {}))
        return GasJournalModel(gas, sample_rate_hz=sample_rate_hz or None,
                               with_acceleration=with_acceleration)
    if not sample_rate_hz:
        raise ParameterError("sample_rate_hz", sample_rate_hz, "> 0 for the ball_bearing model")
    params = SimParams.from_preset(preset, **(overrides or {}))
    return BallBearingRotor(params, sample_rate_hz=sample_rate_hz,
                            with_acceleration=with_acceleration)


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
