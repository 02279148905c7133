"""Sliding analysis windows over a stream of vibration blocks (no ROS).

The buffer keeps the most recent ``window_s`` of contiguous samples and emits a
window every ``hop_s``. It never invents data: a sample-index gap, a backward or
out-of-order stamp (a looping bag), a changed sample rate or channel set, or
non-finite samples reset the buffer (the offending block is dropped when it is
itself bad) and the reason is returned so the node can log a throttled warning.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from rotorcm.signals import ShaftReference, VibrationBlock
from rotorcm.validation import check_range

__all__ = ["Event", "PushResult", "WindowBuffer"]


class Event(Enum):
    """What happened to a pushed block besides being appended."""

    NONE = "none"
    GAP = "sample-index gap (dropped samples)"
    BACKWARD = "stamp went backwards (bag loop or restart)"
    FORMAT = "sample rate, channel set or unit changed"
    NONFINITE = "NaN/Inf samples (block dropped)"
    OVERLAP = "sample index went back (duplicate or out-of-order block dropped)"


@dataclass(frozen=True, slots=True)
class PushResult:
    """Outcome of :meth:`WindowBuffer.push`: the event and whether the buffer was reset."""

    event: Event
    reset: bool
    dropped_samples: int = 0


class WindowBuffer:
    """Ring of the last ``window_s`` seconds of samples, emitting every ``hop_s``.

    Parameters
    ----------
    window_s : float
        Window length (s), > 0.
    hop_s : float
        Time between emitted windows (s), in (0, window_s].
    """

    def __init__(self, *, window_s: float, hop_s: float) -> None:
        self.window_s = check_range("window_s", window_s, 0.0, 3600.0, lo_open=True)
        self.hop_s = check_range("hop_s", hop_s, 0.0, self.window_s, lo_open=True)
        self.reset()

    def reset(self) -> None:
        """Forget everything (format, samples, keyphasors)."""
        self._fmt: tuple | None = None
        self._chunks: list[np.ndarray] = []
        self._n = 0
        self._first_index = 0
        self._stamp0_ns = 0
        self._next_index: int | None = None
        self._last_stamp_ns: int | None = None
        self._since_emit = 0
        self._keyphasors: list[np.ndarray] = []
        self._speeds: list[float] = []
        self.fs = 0.0
        self.template: VibrationBlock | None = None

    @property
    def n_window(self) -> int:
        """Samples per window at the current rate."""
        return int(round(self.window_s * self.fs)) if self.fs else 0

    @property
    def buffered_s(self) -> float:
        """Seconds of contiguous samples currently buffered."""
        return self._n / self.fs if self.fs else 0.0

    def push(self, block: VibrationBlock) -> PushResult:
        """Append ``block``; see the class docstring for the reset rules."""
        if not np.all(np.isfinite(block.samples)):
            self.reset()
            return PushResult(Event.NONFINITE, True, block.n_samples)
        fmt = (block.sample_rate_hz, block.channel_names, block.unit, int(block.quantity))
        event, reset, dropped = Event.NONE, False, 0
        if self._fmt is not None and self._next_index is not None:
            if fmt != self._fmt:
                event = Event.FORMAT
            elif self._last_stamp_ns is not None and block.stamp_ns < self._last_stamp_ns:
                event = Event.BACKWARD
            elif block.first_sample_index < self._next_index:
                return PushResult(Event.OVERLAP, False, block.n_samples)
            elif block.first_sample_index > self._next_index:
                event, dropped = Event.GAP, block.first_sample_index - self._next_index
            if event is not Event.NONE:
                self.reset()
                reset = True
        if self._fmt is None:
            self._fmt = fmt
            self.fs = block.sample_rate_hz
            self._first_index = block.first_sample_index
            self._stamp0_ns = block.stamp_ns
            self.template = block
        self._chunks.append(block.samples)
        self._n += block.n_samples
        self._since_emit += block.n_samples
        self._next_index = block.next_sample_index
        self._last_stamp_ns = block.stamp_ns
        self._trim()
        return PushResult(event, reset, dropped)

    def push_shaft(self, ref: ShaftReference) -> None:
        """Remember keyphasor instants and speed for the windows."""
        if self._keyphasors and ref.keyphasor_ns.size and self._keyphasors[-1].size and \
                ref.keyphasor_ns[0] <= self._keyphasors[-1][-1]:
            self._keyphasors.clear()
            self._speeds.clear()
        self._keyphasors.append(ref.keyphasor_ns)
        self._speeds.append(ref.shaft_speed_hz)
        del self._keyphasors[:-4096]
        del self._speeds[:-4096]

    def _trim(self) -> None:
        keep = max(self.n_window, 1)
        while self._chunks and self._n - self._chunks[0].shape[1] >= keep:
            n0 = self._chunks.pop(0).shape[1]
            self._n -= n0
            self._first_index += n0
            self._stamp0_ns += int(round(n0 * 1e9 / self.fs))

    def ready(self) -> bool:
        """True when a full window is buffered and ``hop_s`` of new samples arrived."""
        return (self.fs > 0 and self._n >= self.n_window
                and self._since_emit >= int(round(self.hop_s * self.fs)))

    def window(self) -> tuple[VibrationBlock, np.ndarray, float]:
        """The latest full window, its keyphasor instants (ns) and mean shaft speed (Hz).

        Resets the hop counter. Keyphasors outside the window are left out; the speed
        is NaN when no shaft reference was pushed.
        """
        data = np.concatenate(self._chunks, axis=1)[:, -self.n_window:]
        start_index = self._first_index + (self._n - self.n_window)
        stamp = self._stamp0_ns + int(round((self._n - self.n_window) * 1e9 / self.fs))
        self._since_emit = 0
        t = self.template
        assert t is not None
        block = VibrationBlock(stamp_ns=stamp, frame_id=t.frame_id, quantity=t.quantity,
                               unit=t.unit, sample_rate_hz=t.sample_rate_hz,
                               first_sample_index=start_index, channel_names=t.channel_names,
                               samples=data)
        end = stamp + int(round(self.n_window * 1e9 / self.fs))
        kp = np.concatenate(self._keyphasors) if self._keyphasors else np.zeros(0, np.int64)
        kp = kp[(kp >= stamp) & (kp < end)]
        speed = float(np.mean(self._speeds[-16:])) if self._speeds else float("nan")
        return block, kp, speed
