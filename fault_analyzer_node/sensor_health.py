"""Sensor health of a vibration record: is the input fit for a diagnosis? (no rclpy).

A dead, saturated or broken sensor produces records the fault rules read as a machine
state: an all-zero channel is "healthy, period-1", a NaN burst is silently dropped. The
checks below run before any fault rule; a record with a problem gets no fault verdict and
the status ERROR "sensor fault: …" (:func:`rotorcm.health.sensor_fault_status`).

Checks (per channel, vectorised over all channels at once, no per-sample loop):

- **non-finite**: any NaN or ±Inf sample;
- **flat line**: AC RMS (standard deviation) at or below a floor, ``max(flat_rms_floor,
  1e-9 · max|x|)``; the absolute floor defaults by quantity for SI units
  (:data:`FLAT_RMS_FLOOR`: 1 pm, 1 nm/s, 1 µm/s², 1 µN), far below any real machine's
  vibration and far above float64 rounding of a constant;
- **clipping / saturation**: samples equal to the channel's maximum or minimum that sit in
  runs of at least ``clip_run_samples`` equal consecutive values, more than
  ``clip_fraction`` of the channel (a continuous signal attains its extreme once; a
  saturated one sits on the rail);
- **dropout**: samples in runs of at least ``dropout_run_samples`` equal consecutive values
  away from the extremes (sample-and-hold or zeroed samples of a lost link), plus the
  samples lost in stream gaps the caller counted, as a fraction of the record plus the lost
  samples, above ``dropout_fraction``;
- **sample rate**: the declared rate changes between blocks by more than ``rate_tol``, or
  the rate implied by consecutive block stamps differs from the declared one by more than
  ``rate_tol`` (median ratio over contiguous block pairs of equal declared rate).

Heavily oversampled, coarsely quantised signals sit on one ADC level near every peak; the
run lengths (default 8 and 16 samples) keep those apart from clipping and dropouts down to
about 2000 samples per period at 12 bits of the signal's own range.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from rotorcm.signals import Quantity
from rotorcm.validation import check_int, check_range

__all__ = [
    "FLAT_RMS_FLOOR",
    "Problem",
    "SensorHealth",
    "SensorLimits",
    "SensorProblem",
    "check_gaps",
    "check_rates",
    "check_samples",
]

#: default absolute flat-line floor of the AC RMS per quantity, in its SI unit
FLAT_RMS_FLOOR: dict[Quantity, float] = {
    Quantity.DISPLACEMENT: 1e-12,  # m
    Quantity.VELOCITY: 1e-9,  # m/s
    Quantity.ACCELERATION: 1e-6,  # m/s^2
    Quantity.FORCE: 1e-6,  # N
}


class Problem(Enum):
    """Kinds of sensor problem."""

    NONFINITE = "non-finite samples"
    FLAT = "flat line"
    CLIPPING = "clipping"
    DROPOUT = "dropout"
    SAMPLE_RATE = "sample rate"


@dataclass(frozen=True, slots=True)
class SensorLimits:
    """Thresholds of the sensor checks (see the module docstring).

    Attributes
    ----------
    flat_rms_floor : float or None
        Absolute AC-RMS floor in the record's unit; None = :data:`FLAT_RMS_FLOOR` of the
        quantity when the unit is its SI unit, else 0 (only the relative floor).
    clip_run_samples : int
        Minimum run of equal samples at an extreme that counts as clipped (samples).
    clip_fraction : float
        Clipped fraction of a channel above which it is reported (–).
    dropout_run_samples : int
        Minimum run of equal samples away from the extremes that counts as a dropout.
    dropout_fraction : float
        Dropout fraction above which it is reported (–).
    rate_tol : float
        Allowed relative sample-rate difference (–).
    """

    flat_rms_floor: float | None = None
    clip_run_samples: int = 8
    clip_fraction: float = 1e-3
    dropout_run_samples: int = 16
    dropout_fraction: float = 0.05
    rate_tol: float = 0.02

    def __post_init__(self) -> None:
        if self.flat_rms_floor is not None:
            check_range("flat_rms_floor", self.flat_rms_floor, 0.0)
        check_int("clip_run_samples", self.clip_run_samples, 2, 10**9)
        check_range("clip_fraction", self.clip_fraction, 0.0, 1.0)
        check_int("dropout_run_samples", self.dropout_run_samples, 2, 10**9)
        check_range("dropout_fraction", self.dropout_fraction, 0.0, 1.0)
        check_range("rate_tol", self.rate_tol, 0.0, 1.0, lo_open=True)

    def floor(self, quantity: Quantity, unit: str) -> float:
        """Absolute flat-line floor for a record of ``quantity`` in ``unit``."""
        if self.flat_rms_floor is not None:
            return self.flat_rms_floor
        return FLAT_RMS_FLOOR[quantity] if unit == quantity.si_unit else 0.0


@dataclass(frozen=True, slots=True)
class SensorProblem:
    """One problem: its kind, the channel ("" = the whole stream) and what was seen."""

    kind: Problem
    channel: str
    detail: str

    def __str__(self) -> str:
        where = f"{self.channel}: " if self.channel else ""
        return f"{where}{self.kind.value} ({self.detail})"


@dataclass(frozen=True, slots=True)
class SensorHealth:
    """Result of the sensor checks; ``problems`` empty = the sensor looks sound."""

    problems: tuple[SensorProblem, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        """True when no problem was found."""
        return not self.problems

    @property
    def status(self) -> str:
        """``ok`` or ``fault`` (the ``sensor.status`` of ``rotorcm analyze --json``)."""
        return "ok" if self.ok else "fault"

    @property
    def message(self) -> str:
        """``sensor fault: <problem>; <problem>`` ("" when sound)."""
        return "" if self.ok else "sensor fault: " + "; ".join(map(str, self.problems))

    def as_dict(self) -> dict[str, object]:
        """``{status, problems[]}`` (problems as strings)."""
        return {"status": self.status, "problems": [str(p) for p in self.problems]}

    def __add__(self, other: SensorHealth) -> SensorHealth:
        return SensorHealth(self.problems + other.problems)


def _runs(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Runs of ≥ 2 equal consecutive samples of every row: (row, first sample, length)."""
    n_ch, n = x.shape
    eq = x[:, 1:] == x[:, :-1]  # eq[:, k]: x[k + 1] == x[k]
    if not eq.any():  # the usual case of a live signal: no run at all
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    e = np.zeros((n_ch, n + 1), dtype=bool)
    e[:, 1:n] = eq  # e[:, j] = x[j] == x[j - 1]; False at both ends of every row
    edges = np.flatnonzero(e[:, 1:] != e[:, :-1])  # pairs (run start, run end) per row
    first, last = edges[0::2], edges[1::2]
    return first // n, first % n, last - first + 1


def check_samples(samples: np.ndarray, channel_names: Sequence[str], *, quantity: Quantity,
                  unit: str, limits: SensorLimits | None = None,
                  missing_samples: int = 0) -> SensorHealth:
    """Non-finite, flat, clipped and dropout checks of one record.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        The record.
    channel_names : sequence of str
        One name per row.
    quantity : Quantity
        Measured quantity (selects the default flat-line floor).
    unit : str
        Unit of the samples.
    limits : SensorLimits, optional
    missing_samples : int
        Samples per channel lost in stream gaps before or inside the record (counted into
        the dropout fraction).

    Returns
    -------
    SensorHealth
    """
    lim = limits or SensorLimits()
    x = np.asarray(samples, dtype=np.float64)
    names = list(channel_names)
    if x.ndim != 2 or x.shape[0] != len(names) or x.shape[1] == 0:
        return SensorHealth()  # shape errors are the analysis' to report
    n = x.shape[1]
    problems: list[SensorProblem] = []
    finite = np.isfinite(x)
    n_bad = n - np.count_nonzero(finite, axis=1)
    for i in np.flatnonzero(n_bad):
        problems.append(SensorProblem(Problem.NONFINITE, names[i],
                                      f"{n_bad[i]} of {n} samples NaN/Inf"))
    xf = x if not n_bad.any() else np.where(finite, x, 0.0)
    rms = np.std(xf, axis=1)
    peak = np.max(np.abs(xf), axis=1)
    floor = np.maximum(lim.floor(quantity, unit), 1e-9 * peak)
    flat = (rms <= floor) & (n_bad < n)
    for i in np.flatnonzero(flat):
        problems.append(SensorProblem(Problem.FLAT, names[i],
                                      f"RMS {rms[i]:.3g} {unit} at or below {floor[i]:.3g}"))
    if n >= 2:
        row, start, length = _runs(xf)
        value = xf[row, start]
        extreme = (value == xf.max(axis=1)[row]) | (value == xf.min(axis=1)[row])
        clip = extreme & (length >= lim.clip_run_samples)
        held = ~extreme & (length >= lim.dropout_run_samples)
        n_ch = x.shape[0]
        clipped = np.bincount(row[clip], weights=length[clip], minlength=n_ch)
        dropped = np.bincount(row[held], weights=length[held], minlength=n_ch)
        sound = ~flat & (n_bad < n)
        for i in np.flatnonzero(sound & (clipped > lim.clip_fraction * n)):
            problems.append(SensorProblem(Problem.CLIPPING, names[i],
                                          f"{clipped[i] / n:.1%} of samples held at the "
                                          "extreme value"))
        frac = (dropped + missing_samples) / (n + missing_samples)
        for i in np.flatnonzero(sound & (frac > lim.dropout_fraction)):
            problems.append(SensorProblem(Problem.DROPOUT, names[i],
                                          f"{frac[i]:.1%} of samples held or lost"))
    return SensorHealth(tuple(problems))


def check_rates(stamps_ns: Sequence[int] | np.ndarray,
                first_sample_index: Sequence[int] | np.ndarray,
                n_samples: Sequence[int] | np.ndarray,
                rates_hz: Sequence[float] | np.ndarray, *,
                limits: SensorLimits | None = None) -> SensorHealth:
    """Sample-rate checks over the blocks of a stream (one entry per block).

    Parameters
    ----------
    stamps_ns : array_like of int
        Stamp of each block's first sample (ns).
    first_sample_index : array_like of int
        Running index of each block's first sample.
    n_samples : array_like of int
        Samples per channel of each block.
    rates_hz : array_like of float
        Declared sample rate of each block (Hz).
    limits : SensorLimits, optional

    Returns
    -------
    SensorHealth
        A SAMPLE_RATE problem when the declared rate changes between blocks, or when the
        rate implied by the stamps of contiguous block pairs differs from the declared one
        (median ratio), by more than ``limits.rate_tol``.
    """
    lim = limits or SensorLimits()
    rates = np.asarray(rates_hz, dtype=np.float64).reshape(-1)
    if rates.size == 0:
        return SensorHealth()
    problems = []
    lo, hi = float(np.min(rates)), float(np.max(rates))
    if hi > lo * (1.0 + lim.rate_tol):
        changes = int(np.count_nonzero(np.abs(np.diff(rates)) > lim.rate_tol * lo))
        problems.append(SensorProblem(Problem.SAMPLE_RATE, "",
                                      f"declared rate changes {changes} times between "
                                      f"{lo:g} and {hi:g} Hz"))
    t = np.asarray(stamps_ns, dtype=np.float64).reshape(-1)
    k = np.asarray(first_sample_index, dtype=np.float64).reshape(-1)  # uint64 indexes
    m = np.asarray(n_samples, dtype=np.float64).reshape(-1)
    if t.size >= 2:
        dt_s = np.diff(t) * 1e-9
        pair = (k[1:] == k[:-1] + m[:-1]) & (dt_s > 0) & (rates[1:] == rates[:-1])
        if np.any(pair):
            ratio = m[:-1][pair] / dt_s[pair] / rates[:-1][pair]
            i = int(np.argsort(ratio)[ratio.size // 2])  # the median pair
            declared = float(rates[:-1][pair][i])
            implied = float(ratio[i]) * declared
            if abs(ratio[i] - 1.0) > lim.rate_tol:
                problems.append(SensorProblem(Problem.SAMPLE_RATE, "",
                                              f"stamps imply {implied:.6g} Hz, blocks "
                                              f"declare {declared:g} Hz"))
    return SensorHealth(tuple(problems))


def check_gaps(first_sample_index: Sequence[int] | np.ndarray,
               n_samples: Sequence[int] | np.ndarray, *,
               limits: SensorLimits | None = None) -> SensorHealth:
    """Dropout of a stream: samples lost in forward jumps of ``first_sample_index``.

    Parameters
    ----------
    first_sample_index, n_samples : array_like of int
        Per block, in arrival order (backward jumps, a restarted stream, count as no loss).
    limits : SensorLimits, optional

    Returns
    -------
    SensorHealth
        A DROPOUT problem when lost / (received + lost) exceeds ``limits.dropout_fraction``.
    """
    lim = limits or SensorLimits()
    k = np.asarray(first_sample_index, dtype=np.float64).reshape(-1)
    m = np.asarray(n_samples, dtype=np.float64).reshape(-1)
    if k.size < 2:
        return SensorHealth()
    jump = k[1:] - (k[:-1] + m[:-1])
    lost = float(np.sum(jump[jump > 0]))
    total = float(np.sum(m)) + lost
    if total > 0 and lost / total > lim.dropout_fraction:
        gaps = int(np.count_nonzero(jump > 0))
        return SensorHealth((SensorProblem(Problem.DROPOUT, "",
                                           f"{lost / total:.1%} of the stream's samples lost "
                                           f"in {gaps} gaps"),))
    return SensorHealth()
