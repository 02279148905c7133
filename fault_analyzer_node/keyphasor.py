"""Keyphasor instants with lost revolutions restored, and the shaft speed from them.

Keyphasor instants arrive in ShaftReference messages over a best-effort topic; a lost
message leaves a hole of one or more revolutions in a window's instants. Taken as they are,
the mean interval (hence the shaft speed and every kinematic frequency) is too long by the
lost share — 2 of 100 revolutions lost puts the speed 2 % low, beyond the slip tolerance of
the line labels — and consecutive Poincaré points are no longer one turn apart. The
intervals are therefore counted in turns: ``n_i = round(Δt_i / T)`` with ``T`` the median
interval, and an interval of ``n_i > 1`` turns gets ``n_i − 1`` instants inserted at equal
spacing (constant speed over the hole).
"""

from __future__ import annotations

import numpy as np

from rotorcm.errors import SignalError

__all__ = ["fill_keyphasor_gaps", "shaft_speed_from_keyphasors"]


def fill_keyphasor_gaps(keyphasor_s: np.ndarray) -> np.ndarray:
    """Keyphasor instants (s) with the instants of lost revolutions re-inserted.

    Parameters
    ----------
    keyphasor_s : array_like, shape (n,)
        Once-per-turn instants (s), strictly increasing, n ≥ 2.

    Returns
    -------
    ndarray
        Instants one turn apart: the given ones plus ``round(Δt/T) − 1`` equally spaced
        instants in every interval longer than 1.5 median intervals ``T``.

    Raises
    ------
    SignalError
        Fewer than 2 instants, NaN, or instants not strictly increasing.
    """
    kp = np.asarray(keyphasor_s, dtype=np.float64).reshape(-1)
    if kp.size < 2:
        msg = f"need at least 2 keyphasor instants, got {kp.size}"
        raise SignalError(msg)
    d = np.diff(kp)
    if not (np.all(np.isfinite(kp)) and np.all(d > 0)):
        msg = "keyphasor instants must be finite and strictly increasing"
        raise SignalError(msg)
    turns = np.maximum(1, np.rint(d / np.median(d))).astype(np.int64)
    if np.all(turns == 1):
        return kp
    # instant j of interval i: kp[i] + j·d[i]/turns[i], j = 0 … turns[i] − 1
    start = np.repeat(kp[:-1], turns)
    step = np.repeat(d / turns, turns)
    j = np.arange(turns.sum()) - np.repeat(np.cumsum(turns) - turns, turns)
    return np.append(start + j * step, kp[-1])


def shaft_speed_from_keyphasors(keyphasor_s: np.ndarray) -> float:
    """Mean shaft speed (Hz) = turns / time between the first and last instant, counting
    the turns of lost revolutions (:func:`fill_keyphasor_gaps`)."""
    kp = fill_keyphasor_gaps(keyphasor_s)
    return float((kp.size - 1) / (kp[-1] - kp[0]))
