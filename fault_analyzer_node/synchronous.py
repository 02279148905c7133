"""Shaft-synchronous part of a record: the time-synchronous average and its removal.

An unbalance is a synchronous force: its response (1X and, through the nonlinear contact
and the cubic shaft, its harmonics n·f_s) is phase-locked to the keyphasor and repeats every
shaft turn. A bearing's defect frequencies (BPFO, BPFI, BSF, FTF) are not integer orders of
the shaft speed, so a bearing fault's response does not repeat per turn. The
time-synchronous average (TSA) over the turns of a record keeps what repeats per turn and
averages the rest away; subtracting it removes the synchronous (discrete) part and leaves
the bearing's response and the noise. This is the first step of the bearing-diagnostic
procedure of Randall & Antoni [1]_ §3.1 ("removal of discrete frequency components ... by
synchronous averaging when a tacho signal is available"): without it a large 1X line
dominates the band-passed signal of the kurtogram (a sine has kurtosis −1.5) and its cross
term with the impacts shifts the squared envelope spectrum by f_s, so an unbalance hides a
spall.

The shaft angle of each sample comes from the keyphasor instants (linear between pulses, so
slow speed changes are followed) or, without them, from a constant shaft speed. The turn is
cut into ``bins`` angle bins (about one per sample); the TSA is the mean of each bin over
the turns, evaluated at each sample's angle by periodic linear interpolation.

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520.
.. [2] P. D. McFadden, "A revised model for the extraction of periodic waveforms by time
   domain averaging", Mech. Syst. Signal Process. 1 (1987) 83–95.
"""

from __future__ import annotations

import numpy as np

from fault_analyzer_node._input import as_float_array, check_rate
from rotorcm.errors import SignalError
from rotorcm.validation import check_range

__all__ = ["MIN_TURNS", "remove_synchronous", "shaft_turns", "synchronous_average"]

#: turns a record must hold for its synchronous average to mean anything (–): the
#: non-synchronous part averages down as 1/√turns, so 16 turns leave a quarter of it (−12 dB)
MIN_TURNS = 16


def shaft_turns(n_samples: int, sample_rate_hz: float, *, shaft_hz: float | None = None,
                keyphasor_s: np.ndarray | None = None) -> np.ndarray:
    """Shaft angle of every sample in turns (0 at the first keyphasor pulse, or at t = 0).

    Parameters
    ----------
    n_samples : int
    sample_rate_hz : float
        Sample rate (Hz).
    shaft_hz : float, optional
        Constant shaft speed (Hz), used when ``keyphasor_s`` is not given.
    keyphasor_s : array_like, optional
        Keyphasor instants relative to the first sample (s), increasing, ≥ 2 of them:
        the angle is linear between pulses and extrapolated with the first / last interval.

    Raises
    ------
    SignalError
        Neither a speed nor ≥ 2 increasing keyphasor instants.
    """
    fs = check_rate(sample_rate_hz)
    t = np.arange(n_samples) / fs
    if keyphasor_s is not None and np.asarray(keyphasor_s).size >= 2:
        kp = np.asarray(keyphasor_s, dtype=np.float64).ravel()
        dk = np.diff(kp)
        if not np.all(np.isfinite(kp)) or np.any(dk <= 0):
            msg = "keyphasor instants must be finite and increasing"
            raise SignalError(msg)
        turns = np.interp(t, kp, np.arange(kp.size, dtype=np.float64))
        lo, hi = t < kp[0], t > kp[-1]
        turns[lo] = (t[lo] - kp[0]) / dk[0]
        turns[hi] = kp.size - 1 + (t[hi] - kp[-1]) / dk[-1]
        return turns
    if shaft_hz is None:
        msg = "the shaft angle needs a shaft speed or keyphasor instants"
        raise SignalError(msg)
    return t * check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)


def synchronous_average(x: np.ndarray, turns: np.ndarray, *, bins: int) -> np.ndarray:
    """The time-synchronous average of ``x`` evaluated at every sample's angle.

    ``x`` (n,) and ``turns`` (n,) the shaft angle in turns; ``bins`` angle bins per turn.
    Bins that no sample falls in are interpolated from their neighbours.
    """
    frac = np.mod(turns, 1.0)
    k = np.minimum((frac * bins).astype(np.int64), bins - 1)
    cnt = np.bincount(k, minlength=bins).astype(np.float64)
    tot = np.bincount(k, weights=x, minlength=bins)
    centres = (np.arange(bins) + 0.5) / bins
    have = cnt > 0
    mean = tot[have] / cnt[have]
    c = centres[have]
    # periodic linear interpolation between the bin centres (one period padded each side)
    cp = np.concatenate((c - 1.0, c, c + 1.0))
    mp = np.concatenate((mean, mean, mean))
    return np.interp(frac, cp, mp)


def remove_synchronous(x: np.ndarray, sample_rate_hz: float, *, shaft_hz: float,
                       keyphasor_s: np.ndarray | None = None) -> np.ndarray:
    """``x`` less its time-synchronous average (see the module docstring).

    Parameters
    ----------
    x : array_like, shape (n,)
        One channel (any quantity).
    sample_rate_hz : float
        Sample rate (Hz).
    shaft_hz : float
        Shaft speed (Hz): the angle without keyphasor and the bin count (about one bin per
        sample of a turn).
    keyphasor_s : array_like, optional
        Keyphasor instants relative to the first sample (s).

    Returns
    -------
    numpy.ndarray
        The non-synchronous part; ``x`` unchanged (a copy) when the record holds fewer than
        :data:`MIN_TURNS` turns.

    Raises
    ------
    SignalError
        NaN samples, a bad rate, speed or keyphasor.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", ndim=(1,), min_samples=2).astype(np.float64)
    f_s = check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)
    turns = shaft_turns(xa.size, fs, shaft_hz=f_s, keyphasor_s=keyphasor_s)
    if turns[-1] - turns[0] < MIN_TURNS:
        return xa.copy()
    bins = max(8, int(round(fs / f_s)))
    return xa - synchronous_average(xa, turns, bins=bins)
