"""Envelope analysis: squared envelope spectrum, fast kurtogram band selection, pre-whitening.

Localized bearing defects produce impacts that excite structural resonances; the fault
repetition rate appears in the spectrum of the squared envelope of a band around such a
resonance [1]_. The band is chosen where the spectral kurtosis is largest, searched over the
1/3-binary tree of the fast kurtogram [2]_; cepstrum pre-whitening (CPW: unit magnitude,
phase kept) can replace or precede the band choice [3]_.

Implementation notes. The band filters are ideal (brick-wall) filters applied in the
frequency domain of the whole record instead of Antoni's quasi-analytic FIR tree: every
level of the tree is one batched inverse FFT of the record's spectrum cut into equal
slices, which gives the complex envelope of every band of the level at its critical rate.
The squared envelope is invariant to the shift of the band to baseband, so the envelope
spectrum is computed at the decimated rate (fast, and no aliasing because the slice is
zero-padded to twice its width).

Edge taper. An FFT filter treats the record as periodic: where ``x(0) ≠ x(n−1)`` (any
record holding low-frequency motion) the periodic extension has a step, whose ``1/f``
spectrum reaches every band, so every band-passed signal starts and ends with a large
transient. Its fourth moment dominates the spectral kurtosis of quiet bands (a simulated
healthy bearing's displacement read SK ≈ 600, an inner-race waviness' acceleration 194;
after the taper 0.3 and 1.0). The record is therefore multiplied by a Tukey window whose
tapered ends (:data:`TAPER_FRACTION` of the record, at least :data:`TAPER_MIN_SAMPLES`
samples) outlast the slowest band filter's response before any band is cut, and the
spectral kurtosis is taken over the untapered middle of each band signal only — the FFT
counterpart of discarding the transients of Antoni's FIR filter bank [2]_ (the taper alone
still leaks a 10⁴ times stronger tone's edges into the quiet bands).

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520.
.. [2] J. Antoni, "Fast computation of the kurtogram for the detection of transient
   faults", Mech. Syst. Signal Process. 21 (2007) 108–124.
.. [3] P. Borghesani, P. Pennacchi, R. B. Randall, N. Sawalhi, R. Ricci, "Application of
   cepstrum pre-whitening for the diagnosis of bearing faults under variable speed
   conditions", Mech. Syst. Signal Process. 36 (2013) 370–384.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.fft as sfft
from scipy.signal import windows

from fault_analyzer_node import _kernels
from fault_analyzer_node._input import as_float_array, check_rate
from fault_analyzer_node.spectra import Spectrum, Window, amplitude_spectrum
from rotorcm.errors import SignalError
from rotorcm.validation import check_int, check_range

__all__ = [
    "BAND_EDGE_ALPHA",
    "BAND_GUARD_SAMPLES",
    "TAPER_FRACTION",
    "TAPER_MIN_SAMPLES",
    "Kurtogram",
    "envelope_views",
    "fast_kurtogram",
    "prewhiten",
    "squared_envelope_spectrum",
    "taper_alpha",
    "tapered_spectrum",
]


#: fraction of the record inside the two tapered ends of the Tukey edge taper (–)
TAPER_FRACTION = 0.02
#: each tapered end spans at least this many samples (the impulse response of the narrowest
#: kurtogram band, 2^(max_level+1) samples, is 128 at level 6) (–)
TAPER_MIN_SAMPLES = 256
#: Tukey ``alpha`` of the spectral mask of each spectral-kurtosis band (–): half-cosine edges
#: over a quarter of the band on either side, so the band filter's impulse response lasts a few
#: samples of the band signal (like Antoni's quasi-analytic FIR filters) instead of a 1/t sinc
BAND_EDGE_ALPHA = 0.5
#: samples of each band signal beyond the tapered ends also left out of the kurtosis (–): a
#: few band-filter response lengths
BAND_GUARD_SAMPLES = 8


def taper_alpha(n: int) -> float:
    """Tukey ``alpha`` (tapered fraction of the record) of an ``n``-sample record."""
    return min(1.0, max(TAPER_FRACTION, 2.0 * TAPER_MIN_SAMPLES / n))


def tapered_spectrum(xa: np.ndarray) -> np.ndarray:
    """One-sided spectrum of the mean-removed, edge-tapered record (last axis)."""
    n = xa.shape[-1]
    w = windows.tukey(n, taper_alpha(n))
    return sfft.rfft((xa - xa.mean(axis=-1, keepdims=True)) * w, axis=-1)


@dataclass(frozen=True, slots=True)
class Kurtogram:
    """Spectral kurtosis over the 1/3-binary band tree.

    Attributes
    ----------
    levels : ndarray
        Level of each row (0, 1, 1.6, 2, 2.6, … as in Antoni 2007).
    kurtosis : list of ndarray
        Spectral kurtosis ``E|c|⁴/(E|c|²)² − 2`` of every band of each level (–).
    band_hz : tuple of float
        Selected band (low, high) (Hz).
    best_level : float
        Level of the selected band.
    best_kurtosis : float
        Its spectral kurtosis (–).
    """

    levels: np.ndarray = field(repr=False)
    kurtosis: list[np.ndarray] = field(repr=False)
    band_hz: tuple[float, float]
    best_level: float
    best_kurtosis: float


def prewhiten(x: np.ndarray) -> np.ndarray:
    """Cepstrum pre-whitening: ``ifft(X/|X|)`` (real cepstrum zeroed, phase kept) [3]_.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)

    Returns
    -------
    ndarray
        Whitened signal (unit-magnitude spectrum), same shape, float64.
    """
    xa = as_float_array(x, "x", min_samples=2).astype(np.float64)
    spec = sfft.rfft(xa - xa.mean(axis=-1, keepdims=True), axis=-1)
    return sfft.irfft(_whitened(spec), n=xa.shape[-1], axis=-1)


def _band_kurtosis(spec: np.ndarray, n_bands: int, edge: float = 0.0) -> np.ndarray:
    """Spectral kurtosis of ``n_bands`` equal slices of the positive-frequency spectrum,
    the fraction ``edge`` of the band signals at either end (the tapered ends) left out."""
    m = spec.shape[-1] // n_bands
    if m < 4:
        return np.zeros(n_bands)
    m = sfft.prev_fast_len(m, real=False)  # 5-smooth slice length (fast FFT); drops < 1 %
    width = spec.shape[-1] // n_bands
    starts = np.arange(n_bands) * width
    idx = starts[:, None] + np.arange(m)[None, :]
    # smooth (half-cosine) band edges: a brick-wall band's impulse response decays as 1/t and
    # spreads what happens at the tapered record ends into the whole band signal
    c = sfft.ifft(spec[idx] * windows.tukey(m, BAND_EDGE_ALPHA), axis=-1, overwrite_x=True)
    a = int(np.ceil(edge * m)) + BAND_GUARD_SAMPLES if edge > 0 else 0
    if 0 < a and 2 * a < m // 2:
        c = np.ascontiguousarray(c[:, a : m - a])
    out = np.empty(n_bands)
    _kernels.band_kurtosis(c, out)
    return out


def fast_kurtogram(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    max_level: int = 6,
    fmin_hz: float = 0.0,
    min_bandwidth_hz: float = 0.0,
) -> Kurtogram:
    """Fast kurtogram of a 1-D signal: band (Hz) of maximum spectral kurtosis [2]_.

    Levels ``k = 0 … max_level`` split [0, fs/2] into ``2^k`` bands, the intermediate
    levels ``k + log2(3) − 1`` into ``3·2^(k−1)`` bands.

    Parameters
    ----------
    x : array_like, shape (n,)
    sample_rate_hz : float
        Sample rate (Hz).
    max_level : int
        Deepest level (band width ``fs/2^(max_level+1)``).
    fmin_hz : float
        Bands whose lower edge is below this are not selected (e.g. to skip shaft lines).
    min_bandwidth_hz : float
        Bands narrower than this are not selected, and levels made of such bands are not
        computed (the envelope spectrum of a band of width B only reaches B/2 … B).

    Returns
    -------
    Kurtogram

    Raises
    ------
    SignalError
        Fewer than 64 samples, NaN.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", ndim=(1,), min_samples=64).astype(np.float64)
    kmax = check_int("max_level", max_level, 1, 12)
    return _kurtogram_from_spectrum(tapered_spectrum(xa), fs, kmax, fmin_hz,
                                    min_bandwidth_hz)


def _kurtogram_from_spectrum(spec_full: np.ndarray, fs: float, kmax: int, fmin_hz: float,
                             min_bandwidth_hz: float) -> Kurtogram:
    spec = spec_full[:-1]
    edge = taper_alpha(2 * (spec_full.shape[-1] - 1)) / 2  # the tapered ends (n even or odd)
    levels, kurt = [], []
    best = (-np.inf, 0.0, (0.0, fs / 2))
    for k in range(kmax + 1):
        for n_bands, level in ((2**k, float(k)), (3 * 2 ** (k - 1), k + np.log2(3) - 1)):
            bw = fs / 2 / n_bands
            if (k == 0 and n_bands != 1) or bw < min_bandwidth_hz:
                continue  # levels with bands too narrow to be selected are not computed
            sk = _band_kurtosis(spec, n_bands, edge)
            levels.append(level)
            kurt.append(sk)
            ok = np.arange(n_bands) * bw >= fmin_hz
            if np.any(ok):
                i = int(np.argmax(np.where(ok, sk, -np.inf)))
                if sk[i] > best[0]:
                    best = (float(sk[i]), level, (i * bw, (i + 1) * bw))
    return Kurtogram(levels=np.array(levels), kurtosis=kurt, band_hz=best[2],
                     best_level=best[1], best_kurtosis=best[0])


def squared_envelope_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    band_hz: tuple[float, float] | None = None,
    whiten: bool = False,
    nperseg_s: float | None = None,
    overlap: float = 0.5,
    window: Window = Window.HANN,
    normalize: bool = True,
) -> Spectrum:
    """Spectrum of the squared envelope of the band-passed (optionally whitened) signal.

    ``c(t)`` = analytic signal of ``x`` restricted to ``band_hz``; the squared envelope
    ``|c|²`` (mean removed) is transformed with :func:`amplitude_spectrum` [1]_. An impact
    train at rate f_d gives lines at ``h f_d``.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal (e.g. acceleration).
    sample_rate_hz : float
        Sample rate (Hz).
    band_hz : (float, float), optional
        Band (Hz); default the whole band (0, fs/2).
    whiten : bool
        Apply cepstrum pre-whitening first.
    nperseg_s : float, optional
        Welch segment length of the envelope spectrum (s); default the whole record.
    normalize : bool
        Divide by the mean squared envelope, so amplitudes are relative (–); otherwise in
        (unit of x)².

    Returns
    -------
    Spectrum
        Frequencies up to the envelope bandwidth (Hz).

    Raises
    ------
    SignalError
        Band outside (0, fs/2] or empty.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", min_samples=16).astype(np.float64)
    check_range("overlap", overlap, 0.0, 1.0, hi_open=True)
    spec = tapered_spectrum(xa)
    return _ses_from_spectrum(spec, xa.shape[-1], fs, band_hz, whiten=whiten,
                              nperseg_s=nperseg_s, overlap=overlap, window=window,
                              normalize=normalize)


def _whitened(spec: np.ndarray) -> np.ndarray:
    """``X/|X|`` (0 where ``X = 0``), any leading shape."""
    flat = spec.reshape(-1, spec.shape[-1])
    out = np.empty(flat.shape, dtype=complex)
    _kernels.unit_phasors(flat, out)
    return out.reshape(spec.shape)


def _ses_from_spectrum(spec: np.ndarray, n: int, fs: float,
                       band_hz: tuple[float, float] | None, *, whiten: bool = False,
                       nperseg_s: float | None = None, overlap: float = 0.5,
                       window: Window = Window.HANN, normalize: bool = True) -> Spectrum:
    """SES from the one-sided spectrum ``spec`` of a record of ``n`` samples."""
    lo, hi = (0.0, fs / 2) if band_hz is None else (float(band_hz[0]), float(band_hz[1]))
    if not (0.0 <= lo < hi <= fs / 2 + 1e-9):
        msg = f"band_hz must satisfy 0 <= low < high <= fs/2 = {fs / 2:g} Hz, got {band_hz}"
        raise SignalError(msg)
    k_lo, k_hi = int(np.ceil(lo * n / fs)), int(np.floor(hi * n / fs))
    k_lo, k_hi = max(k_lo, 1), min(k_hi, spec.shape[-1] - 1)
    width = k_hi - k_lo + 1
    if width < 2:
        msg = f"band {band_hz} Hz holds fewer than 2 frequency bins at n = {n}"
        raise SignalError(msg)
    # any m ≥ 2·width holds the band-limited |c|² without aliasing and gives the same
    # envelope spectrum on the bins k·fs/n; a 5-smooth m keeps the FFTs fast (2·width is
    # often 2·prime: 3× slower)
    m = sfft.next_fast_len(2 * width, real=False)
    lead = spec.shape[:-1]
    band = spec[..., k_lo : k_hi + 1].reshape(-1, width)
    base = np.zeros((band.shape[0], m), dtype=complex)
    if whiten:
        _kernels.unit_phasors(band, base[:, :width])
    else:
        base[:, :width] = band
    c = sfft.ifft(base, axis=-1, overwrite_x=True)
    env = np.empty((band.shape[0], m))
    _kernels.squared_envelope(c, 2.0 * m / n, bool(normalize), env)
    env = env.reshape(*lead, m)
    rate = fs * m / n
    nps = None if nperseg_s is None else max(16, min(m, round(nperseg_s * rate)))
    return amplitude_spectrum(env, rate, nperseg=nps, overlap=overlap, window=window)


def envelope_views(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    max_level: int = 6,
    min_bandwidth_hz: float = 0.0,
) -> tuple[dict[str, Spectrum], Kurtogram]:
    """The three SES views of a 1-D record from one FFT: ``raw``, ``cpw``, ``kurtogram``.

    ``raw`` is the whole band, ``cpw`` the cepstrum pre-whitened whole band, ``kurtogram``
    the band chosen by :func:`fast_kurtogram` (bands narrower than ``min_bandwidth_hz``
    excluded). Same results as the separate calls, one forward FFT instead of four.

    Returns
    -------
    views : dict of str to Spectrum
    kurtogram : Kurtogram
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", ndim=(1,), min_samples=64).astype(np.float64)
    kmax = check_int("max_level", max_level, 1, 12)
    n = xa.size
    spec = tapered_spectrum(xa)
    kg = _kurtogram_from_spectrum(spec, fs, kmax, 0.0, min_bandwidth_hz)
    views = {"raw": _ses_from_spectrum(spec, n, fs, None),
             "cpw": _ses_from_spectrum(spec, n, fs, None, whiten=True),
             "kurtogram": _ses_from_spectrum(spec, n, fs, kg.band_hz)}
    return views, kg
