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

With the window's spectrum (:class:`LineEvidence`, from :func:`line_evidence`) two rules
of the line set come first, because a period-k motion has lines only at multiples of
``f_sec/k`` (the Fourier series of a signal of period k·T_sec [4]_):

0a. a strong line (SNR ≥ the rules' ``min_peak_snr``) off every multiple of ``f_sec/k``
    rules period-k out, whatever the return residual: a weak second frequency (a torus
    whose section stays within ``period_tol`` of a point) is a torus, not period-k. Only
    periods whose harmonics are resolved (``f_sec/k`` ≥ :data:`RESOLVED_BINS` bins) are
    judged so; for the others the return test alone decides.
0b. all strong lines at multiples of ``f_sec/k`` (smallest such k) and a white floor
    between them (the median amplitude of the motion band within :data:`WHITE_FLOOR_RATIO`
    of that of the band above it, where a displacement response has no dynamics left) →
    **period-k**, even when the return residual is above ``period_tol``: white sensor
    noise of a few per cent of the RMS enters every section point (the return residual of
    noisy data is ≈ 2 × the noise fraction of the RMS) but spreads over all bins of the
    spectrum, so the line set and the floor still show that nothing but the k-harmonics
    moves. The return must still hold averaged over blocks: the mean of every residue
    class mod k over each of :data:`DRIFT_BLOCKS` consecutive blocks stays within
    ``period_tol`` × the motion size of its mean over the record, beyond 3 standard errors
    of the white noise (its variance from the band above the motion band; averaging over n
    points divides it by n): a torus whose second frequency is within a bin of the k-grid
    (a whirl at 0.498 X) drifts through its cycle over the window, a noisy period-k does
    not. Only for ``f_sec/k`` ≥
    :data:`LINE_GRID_BINS` bins: a torus's second frequency
    falls within a bin of the k-grid by chance with probability 2 bins / grid spacing
    (≤ 10 % there), and with it all its combination lines; on a finer grid every torus
    near a resonance p/k looks k-harmonic (401/130 is 37/12 to 0.0013 f_s, a tenth of a
    bin of a 4 s window at 90 Hz), and the period needs the return test.

References
----------
.. [1] G. A. Gottwald, I. Melbourne, "A new test for chaos in deterministic systems",
   Proc. R. Soc. Lond. A 460 (2004) 603–611.
.. [2] G. A. Gottwald, I. Melbourne, "On the implementation of the 0–1 test for chaos",
   SIAM J. Appl. Dyn. Syst. 8 (2009) 129–145.
.. [3] H. Kantz, T. Schreiber, *Nonlinear Time Series Analysis*, 2nd ed., CUP 2004, §4
   (nearest-neighbour prediction as a test of determinism).
.. [4] F. C. Moon, *Chaotic and Fractal Dynamics*, Wiley 1992, §2.3 (spectra of periodic,
   subharmonic, quasi-periodic and chaotic motion).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from fault_analyzer_node import _kernels
from fault_analyzer_node._input import as_float_array
from fault_analyzer_node.peaks import find_peaks
from fault_analyzer_node.spectra import Spectrum
from rotorcm.validation import check_int, check_range

__all__ = [
    "DRIFT_BLOCKS",
    "LINE_GRID_BINS",
    "RESOLVED_BINS",
    "WHITE_FLOOR_RATIO",
    "LineEvidence",
    "Motion",
    "MotionKind",
    "MotionThresholds",
    "classify_motion",
    "line_evidence",
    "line_power_fraction",
    "section_motion",
    "zero_one_test",
]

#: a period k is judged by its line set only when the harmonics of f_sec/k lie at least
#: this many bins apart (a Hann line is ±2 bins wide; closer harmonics match any line)
RESOLVED_BINS = 4.0
#: a period k is read from the line set alone (rule 0b) only when the harmonics of f_sec/k
#: lie at least this many bins apart: a torus's second frequency (and with it its
#: combination lines) then falls within ±1 bin of the grid by chance with probability
#: ≤ 2/20 = 10 %
LINE_GRID_BINS = 20.0
#: white floor: median amplitude of the motion band over that of the band above it (–), at
#: most this (6 dB: broadband motion below 3× the noise power; Welch medians of white noise
#: agree to a few per cent over hundreds of bins)
WHITE_FLOOR_RATIO = 2.0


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


@dataclass(frozen=True, slots=True)
class LineEvidence:
    """What the window's spectrum says about the motion (see the module docstring, 0a/0b).

    Attributes
    ----------
    section_hz : float
        Section frequency f_sec (Hz): shaft speed (keyphasor) or VC frequency.
    resolution_hz : float
        Bin spacing of the spectrum (Hz).
    lines_hz : tuple of float
        Frequencies of the strong lines (Hz).
    floor_ratio : float or None
        Median amplitude of the motion band (between the lines) over that of the band above
        it (–); None when there is no band above the motion band.
    section_tol_hz : float
        Uncertainty of ``section_hz`` (Hz): 0 from keyphasors, half a bin when it is a
        spectral peak's frequency (the VC section of a balanced rotor).
    noise_var : float or None
        White-noise variance per sample summed over the channels (unit²), from the band
        above the motion band; None when not measured.
    """

    section_hz: float
    resolution_hz: float
    lines_hz: tuple[float, ...]
    floor_ratio: float | None
    section_tol_hz: float = 0.0
    noise_var: float | None = None

    def harmonic(self, k: int) -> bool | None:
        """All strong lines at multiples of ``f_sec/k`` (None: k not resolved): within a
        bin, plus the section frequency's uncertainty times the multiple of f_sec."""
        base = self.section_hz / k
        if base < RESOLVED_BINS * self.resolution_hz:
            return None
        f = np.asarray(self.lines_hz, dtype=np.float64)
        if f.size == 0:
            return True
        off = np.abs(f - np.round(f / base) * base)
        tol = self.resolution_hz + self.section_tol_hz * f / self.section_hz
        return bool(np.all(off <= tol))

    @property
    def white_floor(self) -> bool:
        """The floor between the lines is white (sensor noise, no broadband motion)."""
        return (self.floor_ratio is not None
                and 1.0 / WHITE_FLOOR_RATIO <= self.floor_ratio <= WHITE_FLOOR_RATIO)


def line_evidence(x: np.ndarray, sample_rate_hz: float, *, section_hz: float,
                  lines_hz: np.ndarray, resolution_hz: float, motion_fmax_hz: float,
                  section_tol_hz: float = 0.0, noise_samples: np.ndarray | None = None
                  ) -> LineEvidence:
    """:class:`LineEvidence` of one channel of the window.

    The floor is read from a Blackman–Harris spectrum of the whole window (sidelobes
    −92 dB, so the skirts of lines 80 dB above a noise floor do not fill the bins between
    them, as a Hann window's would): the median amplitude of the motion band
    ``[f_sec/4, motion_fmax_hz]``, the bins within 5 of its bins plus ``resolution_hz`` of a
    strong line left out, over the median of the band above it up to 95 % of Nyquist (None
    when that band is narrower than the motion band's half, or empty).

    Parameters
    ----------
    x : ndarray, shape (n,)
        Samples of the channel (unit of the signal).
    sample_rate_hz : float
        Sample rate (Hz).
    section_hz : float
        Section frequency (Hz).
    lines_hz : ndarray
        Strong line frequencies (Hz), from the analyzer's spectrum.
    resolution_hz : float
        Bin spacing of the spectrum the lines come from (Hz).
    motion_fmax_hz : float
        Upper end of the motion band, where the analyzer looks for lines (Hz).
    section_tol_hz : float
        Uncertainty of ``section_hz`` (Hz), see :class:`LineEvidence`.
    noise_samples : ndarray, shape (channels, n), optional
        All channels of the section: their white-noise variance from the same high band,
        ``median|X|² / (ln 2 · Σ w²)`` (the median of a complex Gaussian's modulus), summed.

    Returns
    -------
    LineEvidence
    """
    from scipy.signal import get_window

    v = np.asarray(x, dtype=np.float64).reshape(-1)
    lines = np.asarray(lines_hz, dtype=np.float64).reshape(-1)
    ratio = None
    noise_var = None
    if v.size >= 64:
        amp = np.abs(np.fft.rfft((v - v.mean()) * get_window("blackmanharris", v.size)))
        df = sample_rate_hz / v.size
        f = np.arange(amp.size) * df
        low = (f >= 0.25 * section_hz) & (f <= motion_fmax_hz)
        for fl in lines:
            low &= np.abs(f - fl) > 5.0 * df + resolution_hz
        high = (f > motion_fmax_hz) & (f <= 0.95 * sample_rate_hz / 2)
        n_low, n_high = int(np.count_nonzero(low)), int(np.count_nonzero(high))
        if n_low and n_high >= max(16, n_low // 2):
            ref = float(np.median(amp[high]))
            ratio = float(np.median(amp[low]) / ref) if ref > 0 else None
            if noise_samples is not None:
                ns = np.asarray(noise_samples, dtype=np.float64)
                ns = ns.reshape(-1, ns.shape[-1])
                if ns.shape[1] == v.size:
                    w = get_window("blackmanharris", v.size)
                    mags = np.abs(np.fft.rfft((ns - ns.mean(axis=1, keepdims=True)) * w,
                                              axis=1))[:, high]
                    noise_var = float(np.sum(np.median(mags, axis=1) ** 2)
                                      / (math.log(2.0) * float(np.sum(w * w))))
    return LineEvidence(float(section_hz), float(resolution_hz),
                        tuple(float(q) for q in lines), ratio, float(section_tol_hz),
                        noise_var)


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


#: blocks of the record whose residue-class means the averaged return compares: a drift of
#: up to 4 cycles of a near-resonant torus over the window is resolved
DRIFT_BLOCKS = 8


def _block_drift(p: np.ndarray, k: int, noise_var: float) -> float:
    """Largest move of a residue class mod k between :data:`DRIFT_BLOCKS` consecutive
    blocks of the record and its mean over the record, beyond 3 standard errors of the
    white noise (unit of the points): the period-k return averaged over each block, where
    the noise falls as 1/√(points)."""
    m = p.shape[0]
    n_blocks = max(1, min(DRIFT_BLOCKS, m // (2 * k)))
    edges = np.linspace(0, m, n_blocks + 1).round().astype(int)
    idx = np.arange(m)
    worst = 0.0
    for r in range(k):
        cls = idx % k == r
        mean = p[cls].mean(axis=0)
        for lo, hi in itertools.pairwise(edges):
            sel = cls & (idx >= lo) & (idx < hi)
            n = int(np.count_nonzero(sel))
            if n == 0:
                continue
            d = float(np.linalg.norm(p[sel].mean(axis=0) - mean))
            worst = max(worst, d - 3.0 * math.sqrt(noise_var / n))
    return worst


def _embed(points: np.ndarray, dim: int) -> np.ndarray:
    m = points.shape[0] - dim + 1
    return np.hstack([points[i:i + m] for i in range(dim)])


def classify_motion(
    points: np.ndarray,
    *,
    scale: float | None = None,
    thresholds: MotionThresholds | None = None,
    line_fraction: float | None = None,
    lines: LineEvidence | None = None,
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
    lines : LineEvidence, optional
        The window's line set and floor: enables rules 0a and 0b.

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
    if lines is not None:
        ind["floor_ratio"] = (float(lines.floor_ratio) if lines.floor_ratio is not None
                              else float("nan"))
    for k in range(1, min(th.max_period, m // 3) + 1):
        if lines is not None and lines.harmonic(k) is False:
            continue  # rule 0a: a strong line off the k-harmonics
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
    if lines is not None and lines.white_floor:
        # rule 0b: only k-harmonic lines over a white floor (noise in the section points)
        k_lines = next((k for k in range(1, min(th.max_period, m // 3) + 1)
                        if lines.section_hz / k >= LINE_GRID_BINS * lines.resolution_hz
                        and lines.harmonic(k)), None)
        if k_lines is not None and lines.noise_var is not None:
            drift = _block_drift(p, k_lines, lines.noise_var)
            ind["block_drift"] = drift / s
            if drift <= th.period_tol * s:
                ind["period_residual"] = float(_return_residual(p, k_lines) / s)
                return Motion(MotionKind.PERIODIC, k_lines, ind)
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
    lines: LineEvidence | None = None,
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
    lines : LineEvidence, optional
        The window's line set (:func:`line_evidence`), for the line rules of
        :func:`classify_motion`.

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
    return classify_motion(points, scale=scale, thresholds=thresholds, line_fraction=fraction,
                           lines=lines)
