"""Motion type from Poincaré points: period-k, quasi-periodic, chaotic (or unknown).

Rules (docs/model.md §5, "Motion-type classification"):

1. **period-k** (k ≤ ``max_period``): ``q95_n ‖p_{n+k} − p_n‖ < tol · s`` with ``s`` the
   size of the motion (RMS of the signal about its mean if given, else the spread of the
   points), and the same at 8 lags ``j k`` spread up to half the record (the return holds
   over the record: a quasi-periodic orbit near a resonance returns close after k sections
   but drifts over many k); for k ≥ 2 also below ``period_spread_tol`` × the spread of the
   points (k distinct points, not a small circle drawn by a weak incommensurate line); the
   smallest such k. (The 95 % quantile instead of the maximum
   tolerates a few corrupted samples in measured data.)
2. Otherwise the **0–1 test for chaos** (Gottwald & Melbourne [1]_, [2]_, correlation
   method, modified mean-square displacement, median over 64 values of c in (π/5, 4π/5))
   on the section series projected on its first principal axis: K ≈ 0 regular, K ≈ 1
   chaotic or stochastic.
3. K < ``k_chaos`` → **quasi-periodic** (regular but not period ≤ 16: a closed invariant
   curve, e.g. two incommensurate bases or the 401/130 VC/shaft ratio of docs/model.md §4.2, which
   repeats only after 130 turns).
4. K ≥ ``k_chaos``, the section map is deterministic (nearest-neighbour forecast
   error ratio below ``determinism_max``, delay embedding of dimension 3) and, when the
   caller gives it, the spectrum is broadband (fraction of power in the discrete lines
   below ``line_fraction_max``) → **chaotic**. K ≥ ``k_chaos`` with nearly all power in
   lines → **quasi-periodic** (K is unreliable for short, regular series). Otherwise the
   scatter is noise-dominated and the type is **unknown**.

The local linearity (λ2/λ1 of neighbourhoods) is reported as a closed-curve indicator.

References
----------
.. [1] G. A. Gottwald, I. Melbourne, "A new test for chaos in deterministic systems",
   Proc. R. Soc. Lond. A 460 (2004) 603–611.
.. [2] G. A. Gottwald, I. Melbourne, "On the implementation of the 0–1 test for chaos",
   SIAM J. Appl. Dyn. Syst. 8 (2009) 129–145.
.. [3] H. Kantz, T. Schreiber, *Nonlinear Time Series Analysis*, 2nd ed., CUP 2004, §4
   (nearest-neighbour prediction as a test of determinism).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from fault_analyzer_node import _kernels
from fault_analyzer_node._input import as_float_array
from fault_analyzer_node.peaks import find_peaks
from fault_analyzer_node.spectra import Spectrum
from rotorcm.validation import check_int, check_range

__all__ = ["Motion", "MotionKind", "MotionThresholds", "classify_motion", "line_power_fraction",
           "section_motion", "zero_one_test"]


class MotionKind(Enum):
    """Kinds of motion."""

    PERIODIC = "periodic"
    QUASI_PERIODIC = "quasi-periodic"
    CHAOTIC = "chaotic"
    UNKNOWN = "unknown"
    #: the window spans a change of operating state (no motion type, no fault verdict)
    NONSTATIONARY = "nonstationary"


@dataclass(frozen=True, slots=True)
class MotionThresholds:
    """Thresholds of :func:`classify_motion` (dimensionless)."""

    period_tol: float = 1e-2
    period_spread_tol: float = 0.1
    max_period: int = 16
    k_chaos: float = 0.5
    determinism_max: float = 0.3
    min_points: int = 32
    line_fraction_max: float = 0.9

    def __post_init__(self) -> None:
        check_range("period_tol", self.period_tol, 0.0, 1.0, lo_open=True)
        check_range("period_spread_tol", self.period_spread_tol, 0.0, 1.0, lo_open=True)
        check_int("max_period", self.max_period, 1, 1000)
        check_range("k_chaos", self.k_chaos, 0.0, 1.0, lo_open=True, hi_open=True)
        check_range("determinism_max", self.determinism_max, 0.0, 1.0, lo_open=True)
        check_int("min_points", self.min_points, 8)
        check_range("line_fraction_max", self.line_fraction_max, 0.0, 1.0, lo_open=True)


@dataclass(frozen=True, slots=True)
class Motion:
    """Motion type and the indicators behind it."""

    kind: MotionKind
    period: int | None = None
    indicators: dict[str, float] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """``period-<k>``, ``quasi-periodic``, ``chaotic``, ``unknown`` or ``nonstationary``."""
        if self.kind is MotionKind.PERIODIC:
            return f"period-{self.period}"
        return self.kind.value


def zero_one_test(series: np.ndarray, *, n_c: int = 64) -> float:
    """Median K of the 0–1 test over ``n_c`` values of c in (π/5, 4π/5) [2]_.

    Parameters
    ----------
    series : array_like, shape (m,)
        Observable sampled once per section (m ≥ 32).

    Returns
    -------
    float
        K (≈ 0 regular, ≈ 1 chaotic).
    """
    phi = as_float_array(series, "series", ndim=(1,), min_samples=32).astype(np.float64)
    phi = phi - phi.mean()
    if not np.any(phi):
        return 0.0
    # deterministic, non-resonant grid of c (golden-ratio sequence)
    c = np.pi / 5 + (3 * np.pi / 5) * ((np.arange(1, n_c + 1) * 0.6180339887498949) % 1.0)
    k = np.empty(n_c)
    _kernels.zero_one_k(phi, c, max(10, phi.size // 10), k)
    return float(np.median(k))


def _return_residual(p: np.ndarray, lag: int) -> float:
    """95 % quantile of ``‖p_{n+lag} − p_n‖`` over the record."""
    return float(np.quantile(np.linalg.norm(p[lag:] - p[:-lag], axis=1), 0.95))


def _embed(points: np.ndarray, dim: int) -> np.ndarray:
    m = points.shape[0] - dim + 1
    return np.hstack([points[i:i + m] for i in range(dim)])


def classify_motion(
    points: np.ndarray,
    *,
    scale: float | None = None,
    thresholds: MotionThresholds | None = None,
    line_fraction: float | None = None,
) -> Motion:
    """Classify the motion from Poincaré points (rules in the module docstring).

    Parameters
    ----------
    points : array_like, shape (m,) or (m, d)
        Section points (one row per section).
    scale : float, optional
        Size of the motion (e.g. signal RMS about the mean) in the unit of the points;
        default the spread of the points.
    thresholds : MotionThresholds, optional
    line_fraction : float, optional
        Fraction of the signal power in discrete spectral lines (–); enables the
        broadband criterion of rule 4.

    Returns
    -------
    Motion
    """
    th = thresholds or MotionThresholds()
    p = as_float_array(points, "points", ndim=(1, 2), min_samples=1).astype(np.float64)
    p = p.reshape(p.shape[0], -1) if p.ndim == 2 else p[:, None]
    m = p.shape[0]
    if m < th.min_points:
        return Motion(MotionKind.UNKNOWN, indicators={"n_points": float(m)})
    spread = float(np.sqrt(np.sum(np.var(p, axis=0))))
    s = float(scale) if scale is not None and scale > 0 else spread
    ind: dict[str, float] = {"n_points": float(m), "spread": spread, "scale": s}
    if s <= 0.0:
        return Motion(MotionKind.PERIODIC, 1, ind)
    for k in range(1, min(th.max_period, m // 3) + 1):
        res = _return_residual(p, k)
        if res < th.period_tol * s:
            # the return must hold over the whole record, not only after k sections: a
            # quasi-periodic orbit near a resonance p/k (docs/model.md §4.2: 401/130 ≈ 37/12) comes
            # back close after k sections but drifts away over many multiples of k; 8 lags
            # j·k spread up to half the record
            n_mult = max(1, (m // 2) // k)
            mults = np.unique(np.linspace(1, n_mult, min(n_mult, 8)).round().astype(int))
            res = max(res, *(_return_residual(p, int(j) * k) for j in mults))
            # k ≥ 2 distinct points: the return must also be small against their spread (a
            # weak incommensurate line below period_tol·s drifts by a sizeable part of the
            # small section it draws)
            if res < th.period_tol * s and (k == 1 or res < th.period_spread_tol * spread):
                ind["period_residual"] = float(res / s)
                return Motion(MotionKind.PERIODIC, k, ind)
    centred = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    series = centred @ vt[0]
    kval = zero_one_test(series)
    ind["k01"] = kval
    emb = _embed(series[:, None] / (np.std(series) or 1.0), 3)
    ind["determinism"] = float(_kernels.determinism_ratio(np.ascontiguousarray(emb), 2))
    pts2 = _embed(series[:, None], 2) if p.shape[1] == 1 else centred @ vt[:2].T
    lin = np.empty(pts2.shape[0])
    _kernels.local_linearity(np.ascontiguousarray(pts2), min(8, pts2.shape[0] - 1), lin)
    ind["local_linearity"] = float(np.median(lin))
    if line_fraction is not None:
        ind["line_fraction"] = float(line_fraction)
    if kval < th.k_chaos:
        return Motion(MotionKind.QUASI_PERIODIC, indicators=ind)
    if line_fraction is not None and line_fraction >= th.line_fraction_max:
        return Motion(MotionKind.QUASI_PERIODIC, indicators=ind)
    if ind["determinism"] < th.determinism_max:
        return Motion(MotionKind.CHAOTIC, indicators=ind)
    return Motion(MotionKind.UNKNOWN, indicators=ind)


# ------------------------------------------------------------------ the motion pipeline
def line_power_fraction(spectrum: Spectrum, row: int, peak_freqs: np.ndarray, *,
                        harmonics_of_hz: float | None = None) -> float:
    """Fraction of the power of spectrum row ``row`` within ±2 bins of the given lines (–).

    Near 1 for periodic and quasi-periodic motion (all power in discrete lines), lower for
    a broadband (chaotic or noisy) response (docs/model.md §5). With ``harmonics_of_hz`` (the
    section frequency, e.g. the shaft speed for a once-per-turn section) the bins within 2
    bins of its harmonics are left out of both sums: they are constant at the section, and a
    strong 1X line would otherwise hide a broadband rest; 1 when nothing else is left.
    """
    a = np.asarray(spectrum.amplitude, dtype=np.float64)
    a = a[row] if a.ndim == 2 else a
    p = a[1:] ** 2
    if harmonics_of_hz is not None and harmonics_of_hz > 0:
        order = np.asarray(spectrum.freq[1:], dtype=np.float64) / harmonics_of_hz
        sync = np.abs(order - np.round(order)) * harmonics_of_hz <= 2.0 * spectrum.resolution
        rest = np.where(sync, 0.0, p)
        if float(rest.sum()) <= 1e-12 * float(p.sum()):
            return 1.0
        p = rest
    total = float(p.sum())
    if total <= 0:
        return 1.0
    k = np.round(np.asarray(peak_freqs) / spectrum.resolution).astype(int) - 1
    mask = np.zeros(p.size, dtype=bool)
    for d in range(-2, 3):
        kk = k + d
        mask[kk[(kk >= 0) & (kk < p.size)]] = True
    return float(p[mask].sum() / total)


def section_motion(
    points: np.ndarray,
    spectrum: Spectrum,
    *,
    scale: float | None = None,
    row: int = 0,
    line_freqs_hz: np.ndarray | None = None,
    min_snr: float = 4.0,
    harmonics_of_hz: float | None = None,
    thresholds: MotionThresholds | None = None,
) -> Motion:
    """Motion type of a record: spectrum -> peaks -> line fraction -> :func:`classify_motion`.

    The one motion pipeline of the analyzer (:func:`fault_analyzer_node.analysis.analyze`)
    and of the studies (:mod:`rotorcm.apps.study.evaluate`).

    Parameters
    ----------
    points : array_like, shape (m,) or (m, d)
        Poincaré section points of the record.
    spectrum : Spectrum
        Amplitude spectrum of the record (:func:`~fault_analyzer_node.spectra.amplitude_spectrum`).
    scale : float, optional
        Size of the motion in the unit of the points (see :func:`classify_motion`).
    row : int
        Spectrum row (channel) the line fraction is measured on.
    line_freqs_hz : array_like, optional
        The discrete lines (Hz); default: the peaks :func:`~fault_analyzer_node.peaks.find_peaks`
        finds in ``row`` at ``min_snr``.
    min_snr : float
        Peak threshold when the lines are found here (–).
    harmonics_of_hz : float, optional
        Section frequency (Hz) whose harmonics are left out of the line fraction
        (:func:`line_power_fraction`).
    thresholds : MotionThresholds, optional

    Returns
    -------
    Motion

    Raises
    ------
    SignalError
        Too few spectrum bins to find peaks in.
    """
    if line_freqs_hz is None:
        line_freqs_hz = find_peaks(spectrum, row=row, min_snr=min_snr).freq
    fraction = line_power_fraction(spectrum, row, np.asarray(line_freqs_hz),
                                   harmonics_of_hz=harmonics_of_hz)
    return classify_motion(points, scale=scale, thresholds=thresholds, line_fraction=fraction)
