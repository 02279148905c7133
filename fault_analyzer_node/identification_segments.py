"""Cut a continuous stepped-sine recording into per-step excitation records.

A stepped-sine test (docs/model.md §7, seed 001) excites one direction at one frequency at a time.
With the schedule known (the simulator stores it in the bag's ``custom_data`` under
``rotorcm.excitation``) each step's record window is taken from it. Without a schedule the
steps are found from the force itself: the signal is cut into short windows, each window
gets its dominant force direction (larger RMS) and its frequency (three-term recurrence of
that component's differences); consecutive windows with the same direction and a frequency
within ``frequency_rel_tol`` form a step, whose first ``settle_fraction`` is dropped (transient).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import cast

import numpy as np

from fault_analyzer_node.identification import (
    ExcitationRecord,
    IdentificationConfig,
    IdentificationMethod,
    IdentificationResult,
    identify_records,
)
from fault_analyzer_node.identification_harmonic import IdentificationError
from rotorcm.validation import check_range

__all__ = [
    "StepWindow",
    "detect_steps",
    "identify_time_series",
    "records_from_steps",
    "split_channels",
]

#: (frequency_hz, record_start_s, end_s)
StepWindow = tuple[float, float, float]


def _as_window(step: object) -> StepWindow:
    if isinstance(step, Mapping):
        return (float(step["frequency_hz"]), float(step["record_start_s"]),
                float(step["end_s"]))
    f, a, b = cast("Sequence[float]", step)
    return float(f), float(a), float(b)


def records_from_steps(t_s: np.ndarray, force_n: np.ndarray, response_m: np.ndarray,
                       steps: Iterable[object]) -> list[ExcitationRecord]:
    """Excitation records of the step windows ``[record_start_s, end_s)``.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample instants (s), increasing.
    force_n : ndarray, shape (2, n)
        Force ``[x, y]`` (N).
    response_m : ndarray, shape (2, n)
        Displacement ``[x, y]`` (m).
    steps : iterable
        Mappings with ``frequency_hz``, ``record_start_s``, ``end_s`` (as in
        ``SteppedSine.to_json``) or ``(frequency_hz, record_start_s, end_s)`` tuples.

    Returns
    -------
    list of ExcitationRecord
        One per step that has at least 8 samples in its window.

    Raises
    ------
    IdentificationError
        Shape mismatch, or no step window holds samples.
    """
    t = np.asarray(t_s, dtype=np.float64)
    f = np.asarray(force_n, dtype=np.float64)
    q = np.asarray(response_m, dtype=np.float64)
    if f.shape != (2, t.size) or q.shape != (2, t.size):
        msg = (f"force {f.shape} and response {q.shape} must both be (2, {t.size}) like "
               "the time axis")
        raise IdentificationError(msg)
    out = []
    for step in steps:
        freq, a, b = _as_window(step)
        i0, i1 = np.searchsorted(t, a - 1e-12), np.searchsorted(t, b - 1e-12)
        if i1 - i0 >= 8:
            out.append(ExcitationRecord(t[i0:i1], f[:, i0:i1], q[:, i0:i1], freq))
    if not out:
        msg = "no step window of the schedule contains samples of the recording"
        raise IdentificationError(msg)
    return out


def _window_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Frequency of a sampled sinusoid from the three-term recurrence (Hz); NaN if none.

    The differences ``d_k = y_{k+1} − y_k`` remove any offset and still obey
    ``d_{k+1} + d_{k−1} = 2 cos(ωΔ) d_k``; ``cos(ωΔ)`` is its least-squares estimate, so a
    window may hold less than one period.
    """
    d = np.diff(y)
    den = 2.0 * float(np.dot(d[1:-1], d[1:-1]))
    if d.size < 3 or den <= 0.0:
        return math.nan
    c = float(np.dot(d[1:-1], d[2:] + d[:-2])) / den
    if not -1.0 < c < 1.0:
        return math.nan
    return math.acos(c) / (2.0 * math.pi * float(np.mean(np.diff(t))))


def _labels(t: np.ndarray, f: np.ndarray, n_w: int, peak: float
            ) -> list[tuple[int, float, int, int]]:
    """(direction or −1 when idle, frequency, i0, i1) of consecutive windows of n_w samples."""
    labels = []
    for i0 in range(0, t.size - n_w + 1, n_w):
        i1 = i0 + n_w
        rms = np.sqrt(np.mean(f[:, i0:i1] ** 2, axis=1))
        if rms.max() < 1e-3 * peak:
            labels.append((-1, math.nan, i0, i1))
            continue
        d = int(np.argmax(rms))
        labels.append((d, _window_frequency(t[i0:i1], f[d, i0:i1]), i0, i1))
    return labels


def detect_steps(t_s: np.ndarray, force_n: np.ndarray, *, window_s: float | None = None,
                 frequency_rel_tol: float = 0.02, settle_fraction: float = 0.25,
                 min_windows: int = 3) -> list[StepWindow]:
    """Find the steps of a stepped-sine force record without a schedule.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample instants (s).
    force_n : ndarray, shape (2, n)
        Force ``[x, y]`` (N).
    window_s : float, optional
        Analysis window (s), > 0; default 128 samples. A window may be shorter than a
        period; a step must span at least ``min_windows`` windows.
    frequency_rel_tol : float
        Windows whose frequencies differ by less than this fraction belong to one step (1).
    settle_fraction : float
        Leading part of each step dropped as transient (1), in [0, 0.9].
    min_windows : int
        Shortest step, in windows.

    Returns
    -------
    list of (frequency_hz, record_start_s, end_s)
        The steps in time order; the frequency is a first estimate (the harmonic fit
        refines it).

    Raises
    ------
    IdentificationError
        No excitation found.
    """
    t = np.asarray(t_s, dtype=np.float64)
    f = np.asarray(force_n, dtype=np.float64)
    check_range("settle_fraction", settle_fraction, 0.0, 0.9)
    if t.size < 16 or f.shape != (2, t.size):
        msg = f"force must be (2, n) with n = {t.size} >= 16 samples"
        raise IdentificationError(msg)
    rate = (t.size - 1) / (t[-1] - t[0])
    peak = np.max(np.abs(f))
    if not peak > 0.0:
        msg = "the force record is identically zero: no excitation to identify"
        raise IdentificationError(msg)
    n_w = 128 if window_s is None else max(16, round(
        check_range("window_s", window_s, 0.0, lo_open=True) * rate))
    labels = _labels(t, f, n_w, peak)
    steps: list[StepWindow] = []
    run: list[tuple[int, float, int, int]] = []

    def close() -> None:
        if len(run) >= min_windows:
            # windows at both ends may straddle a switch: drop them, then the settle part
            inner = run[1:-1] if len(run) > 2 else run
            i0, i1 = inner[0][2], inner[-1][3]
            start = t[i0] + settle_fraction * (t[i1 - 1] - t[i0])
            freq = float(np.nanmedian([w[1] for w in run]))
            steps.append((freq, float(start), float(t[i1 - 1]) + 0.5 / rate))

    for lab in labels:
        if lab[0] < 0 or not math.isfinite(lab[1]):
            close()
            run = []
            continue
        if run and (lab[0] != run[-1][0]
                    or abs(lab[1] - run[-1][1]) > frequency_rel_tol * run[-1][1]):
            close()
            run = []
        run.append(lab)
    close()
    if not steps:
        msg = (f"no stepped-sine excitation found (windows of {n_w / rate:g} s with a "
               "steady frequency in one direction)")
        raise IdentificationError(msg)
    return steps


def split_channels(names: Sequence[str], samples: np.ndarray, x: str, y: str) -> np.ndarray:
    """Rows ``x`` and ``y`` of ``samples`` by channel name, shape (2, n).

    Raises
    ------
    IdentificationError
        A channel is missing (the message lists the available ones).
    """
    try:
        return np.vstack([samples[list(names).index(x)], samples[list(names).index(y)]])
    except ValueError:
        msg = f"channels {x!r}, {y!r} not both present; channels are {', '.join(names)}"
        raise IdentificationError(msg) from None


def identify_time_series(t_s: np.ndarray, force_n: np.ndarray, response_m: np.ndarray, *,
                         mass_kg: float, steps: Iterable[object] | None = None,
                         method: IdentificationMethod | str = IdentificationMethod.ONE_STEP,
                         refine: bool = True
                         ) -> tuple[IdentificationResult, list[ExcitationRecord]]:
    """Identify K, B from continuous stepped-sine samples (e.g. a node's buffers).

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample instants (s).
    force_n : ndarray, shape (2, n)
        Excitation force ``[x, y]`` on the excited mass (N).
    response_m : ndarray, shape (2, n)
        Displacement ``[x, y]`` of the excited mass (m).
    mass_kg : float
        Mass of the excited body (kg).
    steps : iterable, optional
        Step windows (see :func:`records_from_steps`); default :func:`detect_steps`.
    method : IdentificationMethod or str
        One- or two-step solution.
    refine : bool
        Refine the step frequencies by nonlinear least squares.

    Returns
    -------
    (IdentificationResult, records)

    Raises
    ------
    IdentificationError
        Ill-posed input (one direction only, too few cycles, NaN, no excitation, ...).
    ParameterError
        Invalid mass or method.
    """
    windows = list(detect_steps(t_s, force_n)) if steps is None else list(steps)
    records = records_from_steps(t_s, force_n, response_m, windows)
    config = IdentificationConfig(mass_kg=mass_kg, method=IdentificationMethod(method))
    return identify_records(records, config, refine=refine), records
