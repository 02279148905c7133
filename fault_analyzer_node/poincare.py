"""Poincaré sections of sampled vibration: once per shaft turn or once per a given period.

Section instants are the keyphasor instants (shaft angle 2πn, docs/model.md §5) or ``t0 + n T`` for
a given period T (e.g. ``T_vc = 1/f_vc`` for a balanced rotor on a perfect bearing). The signal is
evaluated there by 4-point cubic interpolation between samples, not by the nearest sample
(docs/model.md §5: sections at exact times).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fault_analyzer_node import _kernels
from fault_analyzer_node._input import as_float_array, check_rate
from rotorcm.errors import SignalError
from rotorcm.validation import check_range

__all__ = ["PoincareSection", "poincare_section"]


@dataclass(frozen=True, slots=True)
class PoincareSection:
    """Section points.

    Attributes
    ----------
    times_s : ndarray, shape (m,)
        Section instants relative to the first sample (s).
    points : ndarray, shape (m, n_channels)
        Signal values at the instants (unit of the signal).
    period_s : float
        Mean spacing of the instants (s).
    """

    times_s: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    period_s: float


def poincare_section(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    keyphasor_s: np.ndarray | None = None,
    period_s: float | None = None,
    t0_s: float = 0.0,
) -> PoincareSection:
    """Poincaré section of ``x`` at keyphasor instants or every ``period_s``.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Samples; sample k at ``k / sample_rate_hz`` (s).
    sample_rate_hz : float
        Sample rate (Hz).
    keyphasor_s : array_like, optional
        Section instants (s, relative to the first sample); those outside the record
        (with one sample of margin for the cubic stencil) are dropped.
    period_s : float, optional
        Section period (s), used when ``keyphasor_s`` is None.
    t0_s : float
        First instant for ``period_s`` sections (s).

    Returns
    -------
    PoincareSection

    Raises
    ------
    SignalError
        Neither or both of ``keyphasor_s`` / ``period_s`` given, fewer than 2 instants.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", min_samples=4)
    x2 = np.ascontiguousarray(xa.reshape(-1, xa.shape[-1]), dtype=np.float64)
    t_end = (x2.shape[1] - 1) / fs
    if (keyphasor_s is None) == (period_s is None):
        msg = "give exactly one of keyphasor_s or period_s"
        raise SignalError(msg)
    if keyphasor_s is not None:
        t: np.ndarray = np.asarray(keyphasor_s, dtype=np.float64).reshape(-1)
        if t.size > 1 and np.any(np.diff(t) <= 0):
            msg = "keyphasor instants must be strictly ascending"
            raise SignalError(msg)
    else:
        per = check_range("period_s", period_s, 0.0, lo_open=True)
        t0 = check_range("t0_s", t0_s, 0.0)
        t = t0 + per * np.arange(int(np.floor((t_end - t0) / per)) + 1)
    t = t[(t >= 0.0) & (t <= t_end)]
    if t.size < 2:
        msg = f"fewer than 2 section instants inside the record (0 … {t_end:.6g} s)"
        raise SignalError(msg)
    out = np.empty((x2.shape[0], t.size))
    _kernels.interp_cubic(x2, t * fs, out)
    return PoincareSection(times_s=t, points=out.T.copy(), period_s=float(np.mean(np.diff(t))))
