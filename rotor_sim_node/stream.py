"""A simulator stream as the node publishes it (no rclpy).

:class:`SimStream` wraps a model (:func:`rotor_sim_node.models.create_model`) and turns
each ``advance`` into the records of one published chunk: displacement, velocity, shaft
reference and, when an excitation is configured, the force on ``excitation/force``. It
keeps the published sample index (and stamps) contiguous across a model reset, and applies
a harmonic excitation analytically inside the integrator (:mod:`rotor_sim_node.excitation`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from rotor_sim_node.excitation import EXCITATION_CHANNEL_NAMES, HarmonicForce, check_target
from rotor_sim_node.models import create_model, to_records
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

__all__ = ["ExcitationSetting", "SimStream", "StreamChunk", "check_excitation"]


@dataclass(frozen=True, slots=True)
class ExcitationSetting:
    """Harmonic excitation of the stream; amplitude 0 = off.

    Parameters
    ----------
    amplitude_n : float
        Force amplitude (N), ≥ 0.
    frequency_hz : float
        Frequency (Hz), > 0.
    direction : str
        ``x`` or ``y``.
    target : str
        Excited mass (``journals``, ``journal_left``, ``journal_right``, ``disc``; gas model:
        ``sleeve``, ``rotor``).
    """

    amplitude_n: float = 0.0
    frequency_hz: float = 50.0
    direction: str = "x"
    target: str = "journals"


def check_excitation(setting: ExcitationSetting, model: object) -> None:
    """Raise :class:`~rotorcm.errors.ParameterError` if ``setting`` cannot be applied to
    ``model`` (what :meth:`SimStream.set_excitation` would refuse), changing nothing."""
    if setting.amplitude_n > 0:
        force = HarmonicForce(setting.amplitude_n, setting.frequency_hz,
                              setting.direction,  # type: ignore[arg-type]  # coerced
                              setting.target)  # type: ignore[arg-type]  # coerced
        check_target(model, force.target)


@dataclass(frozen=True, slots=True)
class StreamChunk:
    """Records of one published chunk (``force`` is None without excitation,
    ``acceleration`` None unless the stream was built ``with_acceleration``)."""

    displacement: VibrationBlock
    velocity: VibrationBlock
    shaft: ShaftReference
    force: VibrationBlock | None
    acceleration: VibrationBlock | None = None


class SimStream:
    """Model + contiguous indexing + excitation; see the module docstring.

    Parameters
    ----------
    model, preset, sample_rate_hz, overrides
        As :func:`~rotor_sim_node.models.create_model`.
    start_ns : int
        Clock time of stream sample 0 (ns).
    frame_id : str
        Frame id of the records.
    with_acceleration : bool
        Also produce the acceleration record (accelerometers at the same locations; the
        model's ``noise_acceleration_m_per_s2``). Raises ParameterError for a model without
        accelerations (the gas journal model).
    """

    def __init__(self, *, model: str, preset: str, sample_rate_hz: float, start_ns: int,
                 frame_id: str, overrides: dict[str, Any] | None = None,
                 with_acceleration: bool = False) -> None:
        self.model = create_model(model, preset=preset, sample_rate_hz=sample_rate_hz,
                                  overrides=overrides, with_acceleration=with_acceleration)
        self.start_ns = int(start_ns)
        self.frame_id = frame_id
        self._offset = 0
        self._force: HarmonicForce | None = None
        self.excitation = ExcitationSetting()

    @property
    def sample_index(self) -> int:
        """Published index of the next sample."""
        return self._offset + self.model.sample_index

    @property
    def time_s(self) -> float:
        """Stream time of the next sample (s)."""
        return self.sample_index / self.model.sample_rate_hz

    def update(self, **flat: object) -> None:
        """Change model parameters; the motion continues (raises ParameterError)."""
        self.model.update(**flat)

    def set_excitation(self, setting: ExcitationSetting) -> None:
        """Apply an excitation from the next sample on (raises ParameterError if invalid)."""
        force = None
        if setting.amplitude_n > 0:
            force = HarmonicForce(setting.amplitude_n, setting.frequency_hz,
                                  setting.direction,  # type: ignore[arg-type]  # coerced
                                  setting.target,  # type: ignore[arg-type]  # coerced
                                  start_s=self.model.time_s)
            check_target(self.model, force.target)
        self._force, self.excitation = force, setting

    def reset(self) -> None:
        """Restart the model from equilibrium; published indexes continue."""
        self._offset += self.model.sample_index
        self.model.reset()
        if self._force is not None:
            self.set_excitation(self.excitation)

    def advance(self, n_samples: int) -> StreamChunk:
        """Integrate ``n_samples`` and return the chunk's records."""
        if self._force is None:
            chunk = self.model.advance(n_samples)
        else:
            chunk = self.model.advance(n_samples, excitation=self._force)
        disp, vel, shaft = to_records(chunk, start_ns=self.start_ns, frame_id=self.frame_id,
                                      index_offset=self._offset)
        force = None
        if self._force is not None:
            force = dataclasses.replace(disp, quantity=Quantity.FORCE,
                                        unit=Quantity.FORCE.si_unit,
                                        channel_names=EXCITATION_CHANNEL_NAMES,
                                        samples=self._force.force(chunk.times_s))
        acc = None
        if chunk.acceleration is not None:
            acc = dataclasses.replace(disp, quantity=Quantity.ACCELERATION,
                                      unit=Quantity.ACCELERATION.si_unit,
                                      samples=chunk.acceleration)
        return StreamChunk(disp, vel, shaft, force, acc)
