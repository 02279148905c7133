"""Core data records exchanged between simulator, analyzer, bags and nodes (no ROS).

A :class:`VibrationBlock` is the in-memory twin of ``rotorcm_msgs/msg/VibrationChunk``;
a :class:`ShaftReference` the twin of ``rotorcm_msgs/msg/ShaftReference``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from rotorcm.errors import ParameterError, SignalError

__all__ = ["SENSOR_QUANTITIES", "Quantity", "ShaftReference", "VibrationBlock", "parse_sensors"]


class Quantity(IntEnum):
    """Measured quantity of a vibration channel (values equal the message constants)."""

    DISPLACEMENT = 0
    VELOCITY = 1
    ACCELERATION = 2
    FORCE = 3

    @property
    def si_unit(self) -> str:
        """SI unit string used in messages: ``m``, ``m/s``, ``m/s^2`` or ``N``."""
        return ("m", "m/s", "m/s^2", "N")[int(self)]

    @property
    def topic(self) -> str:
        """Relative topic of the quantity: ``vibration/<name>`` (``excitation/force``)."""
        return "excitation/force" if self is Quantity.FORCE else f"vibration/{self.name.lower()}"


#: sensor quantities a simulator can publish (``sensors`` parameter / ``--sensors`` flag)
SENSOR_QUANTITIES = (Quantity.DISPLACEMENT, Quantity.VELOCITY, Quantity.ACCELERATION)


def parse_sensors(text: str | Sequence[str], *, name: str = "sensors") -> tuple[Quantity, ...]:
    """Sensor set from ``"displacement,velocity,acceleration"`` (any order, no repeats).

    Returns the quantities in :data:`SENSOR_QUANTITIES` order.

    Raises
    ------
    ParameterError
        Empty set, unknown or repeated quantity (``name`` is the parameter named).
    """
    items = [t.strip().lower() for t in (text.split(",") if isinstance(text, str) else text)]
    items = [t for t in items if t]
    allowed = ", ".join(q.name.lower() for q in SENSOR_QUANTITIES)
    known = {q.name.lower(): q for q in SENSOR_QUANTITIES}
    if not items or len(set(items)) != len(items) or any(t not in known for t in items):
        raise ParameterError(name, text, f"a comma-separated, non-empty set of {allowed}")
    return tuple(q for q in SENSOR_QUANTITIES if q.name.lower() in items)


@dataclass(frozen=True, slots=True)
class VibrationBlock:
    """Consecutive, equally spaced samples of one sensor group.

    Parameters
    ----------
    stamp_ns : int
        Time of the first sample (ns since the epoch of the clock in use).
    frame_id : str
        Sensor location.
    quantity : Quantity
        What is measured.
    unit : str
        Unit of ``samples`` (SI unless imported, e.g. ``g``).
    sample_rate_hz : float
        Sample rate (Hz), > 0.
    first_sample_index : int
        Running index of the first sample since the stream started (≥ 0).
    channel_names : tuple of str
        One name per row of ``samples``.
    samples : ndarray, shape (n_channels, n_samples), float64
        The samples.
    """

    stamp_ns: int
    frame_id: str
    quantity: Quantity
    unit: str
    sample_rate_hz: float
    first_sample_index: int
    channel_names: tuple[str, ...]
    samples: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        samples = np.asarray(self.samples, dtype=np.float64)
        if samples.ndim == 1 and len(self.channel_names) == 1:
            samples = samples[np.newaxis, :]
        if samples.ndim != 2 or samples.shape[0] != len(self.channel_names):
            msg = (f"samples must have shape (n_channels={len(self.channel_names)}, n), "
                   f"got {samples.shape}")
            raise SignalError(msg)
        if not (self.sample_rate_hz > 0 and np.isfinite(self.sample_rate_hz)):
            msg = f"sample_rate_hz must be finite and > 0, got {self.sample_rate_hz!r}"
            raise SignalError(msg)
        if self.first_sample_index < 0:
            msg = f"first_sample_index must be >= 0, got {self.first_sample_index}"
            raise SignalError(msg)
        object.__setattr__(self, "samples", samples)
        object.__setattr__(self, "quantity", Quantity(self.quantity))
        object.__setattr__(self, "channel_names", tuple(self.channel_names))

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self.samples.shape[1])

    @property
    def duration_s(self) -> float:
        """Time covered, n_samples / sample_rate_hz (s)."""
        return self.n_samples / self.sample_rate_hz

    @property
    def next_sample_index(self) -> int:
        """Index the next contiguous block must start with."""
        return self.first_sample_index + self.n_samples

    def times_ns(self) -> np.ndarray:
        """Sample instants (ns, int64)."""
        k = np.arange(self.n_samples, dtype=np.float64)
        return self.stamp_ns + np.round(k * 1e9 / self.sample_rate_hz).astype(np.int64)

    def channel(self, name: str) -> np.ndarray:
        """Samples of channel ``name``; raises SignalError listing the channels."""
        try:
            return self.samples[self.channel_names.index(name)]
        except ValueError:
            msg = f"no channel {name!r}; channels are {', '.join(self.channel_names)}"
            raise SignalError(msg) from None


@dataclass(frozen=True, slots=True)
class ShaftReference:
    """Once-per-turn reference over one interval.

    Parameters
    ----------
    stamp_ns : int
        Start of the interval (ns).
    frame_id : str
        Shaft name.
    keyphasor_ns : ndarray of int64
        Instants when the shaft angle passed 2πn, ascending (ns).
    first_revolution_index : int
        Revolution number n of ``keyphasor_ns[0]``.
    shaft_speed_hz : float
        Mean shaft speed over the interval (Hz).
    shaft_angle_rad : float
        Shaft angle at ``stamp_ns`` in [0, 2π) (rad).
    interval_s : float
        Length of the interval (s).
    """

    stamp_ns: int
    frame_id: str
    keyphasor_ns: np.ndarray = field(repr=False)
    first_revolution_index: int
    shaft_speed_hz: float
    shaft_angle_rad: float
    interval_s: float

    def __post_init__(self) -> None:
        kp = np.asarray(self.keyphasor_ns, dtype=np.int64).reshape(-1)
        if kp.size > 1 and np.any(np.diff(kp) <= 0):
            msg = "keyphasor_ns must be strictly ascending"
            raise SignalError(msg)
        object.__setattr__(self, "keyphasor_ns", kp)
