"""Is a window one operating state? Level and speed of its two halves (no rclpy).

A window that spans a change of operating state — a fault appearing, a parameter change of
the machine, a speed change — mixes two responses: its spectrum holds both line sets and its
Poincaré section two attractors, which reads as a new fault or as chaos. Such a window is
reported as *nonstationary* and gets no fault verdict.

Three checks, each between the first and the second half of the window:

- **speed**: the mean shaft speed from the keyphasor intervals differs by more than
  :data:`SPEED_TOL` (1 %, the tolerance within which a healthy baseline still describes the
  machine: VC amplitudes follow the rotor's resonances);
- **level**: the AC RMS over all channels differs by more than the factor
  :data:`LEVEL_RATIO` (1.5, i.e. 3.5 dB). A stationary response, periodic, quasi-periodic or
  chaotic, repeats its RMS over halves of ≥ 25 shaft turns to a few per cent (its slowest
  beat, 1X against VC, averages out); 3.5 dB is far outside that;
- **lines**: a strong directly forced line — 1X (the unbalance) or VC (the varying
  compliance), which a steady state repeats whatever its motion, while in a chaotic response
  the nonlinear harmonics such as 2X wander by 10 dB between halves — within
  :data:`LINE_RANGE_DB` = 20 dB of the strongest bin of the channel with the largest RMS,
  in either half, changes by more than :data:`LINE_RISE_DB`
  = 6 dB (a doubling, the analyzer's baseline alarm). A line that far above the floor is
  measured to within about 1/SNR (≤ 1.4 dB at the rules' SNR of 6), so a doubling is a new
  or vanished line, e.g. an unbalance that appears beside the VC response. Each half's
  line is counted no lower than :data:`LINE_FLOOR_DB` = 6 dB over the larger of the two
  halves' local floors (the median of the bins 3-40 away, :data:`FLOOR_BINS`), because a
  line within a few dB of the floor is moved by the noise and by a chaotic response's
  broadband, whose level a stationary chaotic window need not repeat between halves, not by
  a change of operating state; a line that appears or vanishes well above the floor (the
  demo's added unbalance) or a speed step still flags the window.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FLOOR_BINS", "LEVEL_RATIO", "LINE_FLOOR_DB", "LINE_RANGE_DB", "LINE_RISE_DB",
           "SPEED_TOL", "nonstationary_reason"]

#: largest ratio of the halves' AC RMS of one operating state (–)
LEVEL_RATIO = 1.5
#: largest relative difference of the halves' mean shaft speed of one operating state (–)
SPEED_TOL = 0.01
#: lines compared: within this of the strongest line (dB)
LINE_RANGE_DB = 20.0
#: largest change of a compared line between the halves of one operating state (dB)
LINE_RISE_DB = 6.0
#: a compared line counts no lower than this over the larger of the halves' local floors (dB)
LINE_FLOOR_DB = 6.0
#: the local floor of a line: the median of the bins this far from it on either side (bins)
FLOOR_BINS = (3, 40)


def _local_floor(spec: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Local floor of an amplitude spectrum at bins ``k``: the median of the bins
    FLOOR_BINS[0]..FLOOR_BINS[1] away on either side (clear of the line's Hann main lobe;
    the median ignores the few other lines among them)."""
    lo, hi = FLOOR_BINS
    offs = np.concatenate([np.arange(-hi, -lo + 1), np.arange(lo, hi + 1)])
    idx = np.clip(k[:, None] + offs[None, :], 1, spec.size - 1)
    return np.median(spec[idx], axis=1)


def _line_change_db(x: np.ndarray, sample_rate_hz: float, lines_hz: np.ndarray
                    ) -> tuple[float, float]:
    """Largest change (dB) between the halves of ``x`` (1-D) of a strong forced line, and its
    frequency (Hz): Hann amplitude spectra of the halves, the maximum over ±1 bin at each of
    ``lines_hz``, compared where either half is within LINE_RANGE_DB of its strongest bin,
    each half's amplitude counted no lower than LINE_FLOOR_DB over the larger of the two
    halves' local floors (a line within a few dB of the floor is moved by the noise and by a
    chaotic response's broadband, not by a change of operating state)."""
    half = x.size // 2
    w = np.hanning(half)
    spec = [np.abs(np.fft.rfft((seg - seg.mean()) * w)) for seg in (x[:half], x[half:2 * half])]
    k = np.round(np.asarray(lines_hz, dtype=np.float64) * half / sample_rate_hz).astype(int)
    k = k[(k >= 2) & (k < spec[0].size - 1)]
    if k.size == 0:
        return 0.0, 0.0
    near = np.stack([k - 1, k, k + 1])
    a1, a2 = (a[near].max(axis=0) for a in spec)
    tops = [float(a[1:].max()) for a in spec]
    limit = [t * 10 ** (-LINE_RANGE_DB / 20) for t in tops]
    floor = np.maximum(_local_floor(spec[0], k), _local_floor(spec[1], k))
    clip = floor * 10 ** (LINE_FLOOR_DB / 20)
    strong = ((a1 >= limit[0]) | (a2 >= limit[1])) & ((a1 > clip) | (a2 > clip))
    if not strong.any():
        return 0.0, 0.0
    tiny = max(tops) * 1e-9 + 1e-300
    b1, b2 = np.maximum(a1, clip) + tiny, np.maximum(a2, clip) + tiny
    change = np.where(strong, np.abs(20 * np.log10(b1 / b2)), 0.0)
    i = int(np.argmax(change))
    return float(change[i]), float(k[i] * sample_rate_hz / half)


def nonstationary_reason(samples: np.ndarray, sample_rate_hz: float,
                         keyphasor_s: np.ndarray | None = None,
                         lines_hz: np.ndarray | None = None) -> str:
    """Why the window is not one operating state ("" when it is).

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        Finite samples of the window.
    sample_rate_hz : float
        Sample rate (Hz).
    keyphasor_s : ndarray, optional
        Keyphasor instants relative to the first sample (s).
    lines_hz : ndarray, optional
        The directly forced lines compared between the halves (Hz): 1X and VC, which a
        steady state repeats whatever its motion.
    """
    x = np.asarray(samples, dtype=np.float64)
    n = x.shape[1]
    half = n // 2
    if half < 2:
        return ""
    reasons = []
    if keyphasor_s is not None and keyphasor_s.size >= 6:
        mid = half / sample_rate_hz
        kp = np.asarray(keyphasor_s, dtype=np.float64)
        first, second = np.diff(kp[kp <= mid]), np.diff(kp[kp >= mid])
        if first.size >= 2 and second.size >= 2:
            f1, f2 = 1.0 / first.mean(), 1.0 / second.mean()
            if abs(f2 - f1) > SPEED_TOL * max(f1, f2):
                reasons.append(f"shaft speed {f1:.4g} Hz in the first half, {f2:.4g} Hz in "
                               f"the second (> {100 * SPEED_TOL:g} % apart)")
    main = int(np.argmax(np.var(x, axis=1)))
    change_db, f_hz = (_line_change_db(x[main], sample_rate_hz, lines_hz)
                       if lines_hz is not None else (0.0, 0.0))
    if change_db > LINE_RISE_DB:
        reasons.append(f"a strong line near {f_hz:.4g} Hz changed by {change_db:.1f} dB "
                       f"between the halves (> {LINE_RISE_DB:g} dB)")
    r1 = float(np.sqrt(np.sum(np.var(x[:, :half], axis=1))))
    r2 = float(np.sqrt(np.sum(np.var(x[:, half:], axis=1))))
    lo, hi = sorted((r1, r2))
    if hi > 0 and (lo == 0 or hi / lo > LEVEL_RATIO):
        reasons.append(f"RMS {r1:.3g} in the first half, {r2:.3g} in the second "
                       f"(ratio > {LEVEL_RATIO:g})")
    return "; ".join(reasons)
