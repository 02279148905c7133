"""Amplitude spectra: Welch-averaged, full (x–y whirl) and order (angle-domain) spectra.

All spectra here are *amplitude* spectra: a sine ``A sin(2π f t)`` exactly on a bin reads
``A`` at ``f`` (one-sided), and a circular forward whirl ``x + i y = r e^{i2πft}`` reads
``r`` at ``+f`` in the full spectrum. Segments are averaged in power (RMS averaging), so a
stationary sine keeps its amplitude and noise does not bias it low [1]_.

References
----------
.. [1] P. D. Welch, "The use of fast Fourier transform for the estimation of power spectra",
   IEEE Trans. Audio Electroacoust. 15 (1967) 70–73.
.. [2] W. Southwick, "Full spectrum", Orbit (Bently Nevada) 1993; A. Muszynska,
   *Rotordynamics*, CRC 2005, §2 (forward/backward whirl from an x–y pair).
.. [3] K. R. Fyfe, E. D. S. Munck, "Analysis of computed order tracking", Mech. Syst.
   Signal Process. 11 (1997) 187–205 (resampling to uniform shaft angle).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import scipy.fft as sfft
from scipy.interpolate import CubicSpline

from fault_analyzer_node import _kernels
from fault_analyzer_node._input import as_float_array, check_rate, result_dtype
from rotorcm.errors import SignalError
from rotorcm.validation import check_int, check_range

__all__ = [
    "Spectrum",
    "Window",
    "amplitude_spectrum",
    "full_spectrum",
    "log_amplitude",
    "order_spectrum",
    "resample_to_angle",
    "window_values",
]


class Window(Enum):
    """Analysis windows (names as in :func:`scipy.signal.get_window`)."""

    HANN = "hann"
    HAMMING = "hamming"
    BLACKMAN = "blackman"
    FLATTOP = "flattop"
    RECTANGULAR = "boxcar"


@dataclass(frozen=True, slots=True)
class Spectrum:
    """An amplitude spectrum.

    Attributes
    ----------
    freq : ndarray, shape (n_freq,)
        Frequency axis: Hz for time spectra, orders (multiples of shaft speed) for order
        spectra; negative values in a full spectrum are backward whirl.
    amplitude : ndarray, shape (..., n_freq)
        Amplitude (unit of the input signal), one row per channel.
    resolution : float
        Bin spacing (Hz or orders).
    n_averages : int
        Number of averaged segments.
    window : Window
        Window used.
    axis_unit : str
        ``"Hz"`` or ``"order"``.
    """

    freq: np.ndarray = field(repr=False)
    amplitude: np.ndarray = field(repr=False)
    resolution: float
    n_averages: int
    window: Window
    axis_unit: str = "Hz"


@functools.lru_cache(maxsize=64)
def window_values(window: Window, n: int) -> np.ndarray:
    """Periodic (DFT-even) window of length ``n`` as float64 (cached, read-only)."""
    from scipy.signal import get_window

    w = np.asarray(get_window(Window(window).value, n, fftbins=True), dtype=np.float64)
    w.flags.writeable = False
    return w


def _segments(x: np.ndarray, nperseg: int, overlap: float) -> np.ndarray:
    """View of ``x`` (..., n) as (..., n_seg, nperseg) with the given fractional overlap."""
    step = max(1, round(nperseg * (1.0 - overlap)))
    n = x.shape[-1]
    n_seg = 1 + (n - nperseg) // step
    view = np.lib.stride_tricks.sliding_window_view(x, nperseg, axis=-1)
    return view[..., : n_seg * step : step, :]


def _resolve_nperseg(n: int, nperseg: int | None) -> int:
    if nperseg is None:
        return n
    nps = check_int("nperseg", nperseg, 2)
    if nps > n:
        warnings.warn(f"nperseg = {nps} is greater than input length = {n}, using nperseg = {n}",
                      stacklevel=3)
        nps = n
    return nps


def amplitude_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    nperseg: int | None = None,
    overlap: float = 0.5,
    window: Window = Window.HANN,
    detrend: bool = True,
) -> Spectrum:
    """Welch-averaged one-sided amplitude spectrum.

    ``A_k = 2 |X_k| / Σ w`` per segment (``X_k`` DFT of the windowed segment, ``w`` the
    window), RMS-averaged over segments; DC (and Nyquist for even lengths) are not doubled.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Samples (any unit; the amplitude has the same unit).
    sample_rate_hz : float
        Sample rate (Hz).
    nperseg : int, optional
        Segment length (samples); default the whole record (one segment).
    overlap : float
        Fractional segment overlap in [0, 1).
    window : Window
        Analysis window (Hann default).
    detrend : bool
        Remove each segment's mean before windowing.

    Returns
    -------
    Spectrum
        ``freq`` in Hz, amplitude in the unit of ``x`` (float32 kept for float32 input).

    Raises
    ------
    SignalError
        Empty input, more than two dimensions, NaN/inf, bad sample rate.
    ParameterError
        ``overlap`` outside [0, 1) or ``nperseg`` < 2.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 1000.0
    >>> s = amplitude_spectrum(2.5 * np.sin(2 * np.pi * 50.0 * t), 1000.0)
    >>> round(float(s.amplitude[50]), 6)
    2.5
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", min_samples=2)
    check_range("overlap", overlap, 0.0, 1.0, hi_open=True)
    nps = _resolve_nperseg(xa.shape[-1], nperseg)
    segs = _segments(xa.astype(np.float64, copy=False), nps, overlap)
    w = window_values(window, nps)
    rows = segs.reshape(-1, *segs.shape[-2:]) if segs.ndim == 3 else segs[None]
    tapered = np.empty(rows.shape)
    _kernels.detrend_window(rows, w, bool(detrend), tapered)
    spec = sfft.rfft(tapered, axis=-1, overwrite_x=True)
    amp = np.empty((rows.shape[0], spec.shape[-1]))
    _kernels.rms_amplitude(spec, 2.0 / w.sum(), amp)
    amp = amp.reshape(*segs.shape[:-2], spec.shape[-1])
    amp[..., 0] *= 0.5
    if nps % 2 == 0:
        amp[..., -1] *= 0.5
    return Spectrum(freq=np.fft.rfftfreq(nps, 1.0 / fs), amplitude=amp.astype(result_dtype(xa)),
                    resolution=fs / nps, n_averages=int(segs.shape[-2]), window=Window(window))


def log_amplitude(amplitude: np.ndarray, *, reference: float = 1.0,
                  floor_db: float = -240.0) -> np.ndarray:
    """Amplitude in dB re ``reference``: ``20 log10(A/ref)``, clipped below at ``floor_db``."""
    check_range("reference", reference, 0.0, lo_open=True)
    a = np.asarray(amplitude, dtype=np.float64)
    with np.errstate(divide="ignore"):
        db = 20.0 * np.log10(np.abs(a) / reference)
    return np.maximum(db, floor_db)


def full_spectrum(
    x: np.ndarray,
    y: np.ndarray,
    sample_rate_hz: float,
    *,
    nperseg: int | None = None,
    overlap: float = 0.5,
    window: Window = Window.HANN,
) -> Spectrum:
    """Full (two-sided) spectrum of an x–y probe pair: forward vs backward whirl [2]_.

    The complex signal ``z = x + i y`` is transformed; ``|Z_k|/Σw`` at ``+f`` is the radius
    of the forward (x → y, counter-clockwise) circular component at ``f``, at ``−f`` the
    backward one. A line ``x = a cos ωt, y = b sin ωt`` gives ``(a+b)/2`` forward and
    ``|a−b|/2`` backward.

    Returns
    -------
    Spectrum
        ``freq`` ascending from −fs/2 to fs/2 (Hz); amplitude in the probe unit.

    Raises
    ------
    SignalError
        Shapes of ``x`` and ``y`` differ, empty input, NaN.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", ndim=(1,), min_samples=2)
    ya = as_float_array(y, "y", ndim=(1,), min_samples=2)
    if xa.shape != ya.shape:
        msg = f"x and y must have the same shape, got {xa.shape} and {ya.shape}"
        raise SignalError(msg)
    check_range("overlap", overlap, 0.0, 1.0, hi_open=True)
    nps = _resolve_nperseg(xa.size, nperseg)
    z = xa.astype(np.float64) + 1j * ya.astype(np.float64)
    segs = _segments(z, nps, overlap)
    segs = segs - segs.mean(axis=-1, keepdims=True)
    w = window_values(window, nps)
    spec = np.fft.fftshift(np.fft.fft(segs * w, axis=-1), axes=-1)
    amp = np.sqrt(np.mean(np.abs(spec) ** 2, axis=0)) / w.sum()
    freq = np.fft.fftshift(np.fft.fftfreq(nps, 1.0 / fs))
    return Spectrum(freq=freq, amplitude=amp.astype(result_dtype(xa)), resolution=fs / nps,
                    n_averages=int(segs.shape[0]), window=Window(window))


def resample_to_angle(
    x: np.ndarray,
    sample_rate_hz: float,
    keyphasor_s: np.ndarray,
    *,
    samples_per_rev: int = 64,
) -> np.ndarray:
    """Resample ``x`` to equal shaft-angle steps between the first and last keyphasor [3]_.

    The shaft angle is the revolution count ``n`` at the keyphasor instants ``t_n``; the
    times of uniform angle ``t(θ)`` come from a cubic spline through ``(n, t_n)`` (so a
    speed that drifts within a revolution is followed), and ``x`` is evaluated there by
    4-point cubic (Lagrange) interpolation.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Samples; sample ``k`` is at ``k / sample_rate_hz`` (s).
    sample_rate_hz : float
        Sample rate (Hz).
    keyphasor_s : array_like
        Once-per-turn instants relative to the first sample (s), ascending, ≥ 2.
    samples_per_rev : int
        Angle samples per revolution (must exceed twice the highest order present).

    Returns
    -------
    ndarray, shape (..., n_rev * samples_per_rev)
        Signal at shaft angles ``2π j / samples_per_rev`` after the first keyphasor.

    Raises
    ------
    SignalError
        Fewer than 2 keyphasor instants, not ascending, or outside the record.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", min_samples=4)
    spr = check_int("samples_per_rev", samples_per_rev, 4, 100_000)
    kp = np.asarray(keyphasor_s, dtype=np.float64).reshape(-1)
    if kp.size < 2 or not np.all(np.isfinite(kp)):
        msg = f"need at least 2 finite keyphasor instants, got {kp.size}"
        raise SignalError(msg)
    if np.any(np.diff(kp) <= 0):
        msg = "keyphasor instants must be strictly ascending"
        raise SignalError(msg)
    t_end = (xa.shape[-1] - 1) / fs
    kp = kp[(kp >= 0.0) & (kp <= t_end)]
    if kp.size < 2:
        msg = f"fewer than 2 keyphasor instants inside the record (0 … {t_end:.6g} s)"
        raise SignalError(msg)
    rev = np.arange(kp.size, dtype=np.float64)
    theta = np.arange((kp.size - 1) * spr, dtype=np.float64) / spr
    t_query = CubicSpline(rev, kp)(theta) if kp.size >= 3 else np.interp(theta, rev, kp)
    x2 = np.ascontiguousarray(xa.reshape(-1, xa.shape[-1]), dtype=np.float64)
    out = np.empty((x2.shape[0], t_query.size))
    _kernels.interp_cubic(x2, t_query * fs, out)
    return out.reshape((*xa.shape[:-1], t_query.size)).astype(result_dtype(xa))


def order_spectrum(
    x: np.ndarray,
    sample_rate_hz: float,
    keyphasor_s: np.ndarray,
    *,
    samples_per_rev: int = 64,
    revs_per_segment: int | None = None,
    overlap: float = 0.5,
    window: Window = Window.HANN,
) -> Spectrum:
    """Amplitude spectrum versus shaft order, from keyphasor instants [3]_.

    Lines locked to the shaft angle stay sharp under speed drift (no smearing), unlike in
    the time-domain spectrum.

    Parameters
    ----------
    revs_per_segment : int, optional
        Revolutions per Welch segment (order resolution ``1/revs_per_segment``); default all.

    Returns
    -------
    Spectrum
        ``freq`` in orders (``axis_unit = "order"``), amplitude in the unit of ``x``.
    """
    xr = resample_to_angle(x, sample_rate_hz, keyphasor_s, samples_per_rev=samples_per_rev)
    nps = None if revs_per_segment is None else check_int(
        "revs_per_segment", revs_per_segment, 1) * samples_per_rev
    s = amplitude_spectrum(xr, float(samples_per_rev), nperseg=nps, overlap=overlap,
                           window=window)
    return Spectrum(freq=s.freq, amplitude=s.amplitude, resolution=s.resolution,
                    n_averages=s.n_averages, window=s.window, axis_unit="order")
