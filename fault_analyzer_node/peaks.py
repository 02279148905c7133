"""Spectral peaks above a robust (moving-median) noise floor, with sub-bin interpolation.

The floor at each bin is the median of the amplitude over ``floor_width_bins`` bins around
it: lines occupy few bins, so the median ignores them [1]_. A peak is a local maximum whose
amplitude exceeds ``min_snr`` times the floor. Its frequency and amplitude are refined
between bins: for the Hann window by the exact two-bin ratio formula (Grandke [2]_,
``δ = (2α − 1)/(α + 1)``, ``α`` = larger neighbour / peak bin, amplitude divided by the
window kernel ``sinc(δ)/(1 − δ²)``), for other windows by a parabola through the
log-amplitudes of three bins (Gaussian interpolation).

References
----------
.. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011, §3.6 (median
   "cepstral"/floor estimates and robust thresholds).
.. [2] T. Grandke, "Interpolation algorithms for discrete Fourier transforms of weighted
   signals", IEEE Trans. Instrum. Meas. 32 (1983) 350–355.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fault_analyzer_node._input import as_float_array
from fault_analyzer_node._kernels import block_median_floor
from fault_analyzer_node.spectra import Spectrum, Window
from rotorcm.errors import SignalError
from rotorcm.validation import check_int, check_range

__all__ = ["PeakSet", "find_peaks", "noise_floor", "refine_peaks"]


@dataclass(frozen=True, slots=True)
class PeakSet:
    """Peaks of one spectrum row, strongest first.

    Attributes
    ----------
    freq : ndarray
        Interpolated peak frequencies (axis unit of the spectrum: Hz or order).
    amplitude : ndarray
        Interpolated peak amplitudes (unit of the spectrum).
    snr : ndarray
        Peak amplitude / local floor (–).
    floor : ndarray
        Local floor at each peak (unit of the spectrum).
    resolution : float
        Bin spacing of the spectrum (Hz or order).
    """

    freq: np.ndarray = field(repr=False)
    amplitude: np.ndarray = field(repr=False)
    snr: np.ndarray = field(repr=False)
    floor: np.ndarray = field(repr=False)
    resolution: float

    def __len__(self) -> int:
        return int(self.freq.size)


def noise_floor(amplitude: np.ndarray, *, width_bins: int = 31) -> np.ndarray:
    """Moving median of ``amplitude`` over ``width_bins`` bins (last axis).

    The median is taken over blocks of ``width_bins`` bins advanced by half the
    width and interpolated linearly between block centres (edges held), which costs O(n)
    instead of O(n·w) and differs from the exact running median only by its smoothness.

    Parameters
    ----------
    amplitude : array_like, shape (..., n_freq)
        Amplitude spectrum.
    width_bins : int
        Window length (bins), ≥ 3.

    Returns
    -------
    ndarray
        Floor, same shape as ``amplitude`` (same unit).
    """
    a = as_float_array(amplitude, "amplitude", ndim=(1, 2), min_samples=1).astype(np.float64)
    w = check_int("width_bins", width_bins, 3, 100_001)
    n = a.shape[-1]
    if n <= w:
        return np.broadcast_to(np.median(a, axis=-1, keepdims=True), a.shape).copy()
    flat = np.ascontiguousarray(a.reshape(-1, n))
    out = np.empty_like(flat)
    block_median_floor(flat, w, max(1, w // 2), out)
    return out.reshape(a.shape)


def floor_prefix_length(n: int, n_needed: int, width_bins: int) -> int:
    """Bins of a spectrum of ``n`` bins to give :func:`noise_floor` so that its floor on the
    first ``n_needed`` bins equals the floor of the whole spectrum there.

    The floor at bin ``i`` is interpolated between the medians of blocks whose centres lie
    within one block step of ``i``, so ``n_needed + 2·width + 2`` bins suffice.
    """
    m = n_needed + 2 * width_bins + 2
    return n if m >= n else m


def _hann_kernel(d: np.ndarray) -> np.ndarray:
    """|W(δ)|/W(0) of the Hann window at an offset of δ bins: sinc(δ)/(1 − δ²)."""
    return np.sinc(d) / (1.0 - d * d)


def refine_peaks(amp: np.ndarray, freq: np.ndarray, k: np.ndarray, window: Window,
                 resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Sub-bin frequency and amplitude of the lines at local-maximum bins ``k`` (1 ≤ k < n−1)
    of the amplitude row ``amp``: Grandke's two-bin formula for Hann, else a parabola through
    the log-amplitudes (module docstring)."""
    a0, am, ap = amp[k], amp[k - 1], amp[k + 1]
    if window is Window.HANN:
        right = ap >= am
        alpha = np.where(right, ap, am) / np.maximum(a0, np.finfo(float).tiny)
        d = np.clip((2.0 * alpha - 1.0) / (alpha + 1.0), 0.0, 0.5)
        delta = np.where(right, d, -d)
        pk_amp = a0 / _hann_kernel(delta)
    else:
        la0, lam, lap = (np.log(np.maximum(v, np.finfo(float).tiny)) for v in (a0, am, ap))
        den = lam - 2.0 * la0 + lap
        delta = np.where(den < 0, 0.5 * (lam - lap) / np.where(den < 0, den, -1.0), 0.0)
        delta = np.clip(delta, -0.5, 0.5)
        pk_amp = np.exp(la0 - 0.25 * (lam - lap) * delta)
    return freq[k] + delta * resolution, pk_amp


def find_peaks(
    spectrum: Spectrum,
    *,
    row: int = 0,
    min_snr: float = 4.0,
    floor_width_bins: int = 31,
    max_peaks: int = 40,
    fmin: float = 0.0,
    fmax: float | None = None,
    floor: np.ndarray | None = None,
) -> PeakSet:
    """Local maxima above ``min_snr`` × floor, strongest first, interpolated between bins.

    Parameters
    ----------
    spectrum : Spectrum
        One-sided spectrum (rows = channels).
    row : int
        Channel row to use for a 2-D amplitude.
    min_snr : float
        Threshold on amplitude / floor (–), > 1.
    floor_width_bins : int
        Width of the moving-median floor (bins).
    max_peaks : int
        Keep at most this many peaks (the strongest).
    fmin, fmax : float
        Search band (axis unit); default the whole axis above 0.
    floor : ndarray, optional
        Precomputed floor for this row (skips the median).

    Returns
    -------
    PeakSet

    Raises
    ------
    SignalError
        Spectrum with fewer than 3 bins or a row that does not exist.
    """
    check_range("min_snr", min_snr, 1.0, lo_open=True)
    check_int("max_peaks", max_peaks, 1)
    amp = np.asarray(spectrum.amplitude, dtype=np.float64)
    if amp.ndim == 2:
        if not 0 <= row < amp.shape[0]:
            msg = f"row {row} does not exist: spectrum has {amp.shape[0]} rows"
            raise SignalError(msg)
        amp = amp[row]
    if amp.size < 3:
        msg = f"spectrum needs at least 3 bins, got {amp.size}"
        raise SignalError(msg)
    freq = np.asarray(spectrum.freq, dtype=np.float64)
    hi = freq[-1] if fmax is None else fmax
    if floor is None:
        # the floor at bin i depends on bins within ±width of i only: above fmax it is not
        # needed, so it is computed on the prefix (identical values below fmax)
        n_use = floor_prefix_length(amp.size, int(np.searchsorted(freq, hi, side="right")),
                                    floor_width_bins)
        amp, freq = amp[:n_use], freq[:n_use]
        fl = noise_floor(amp, width_bins=floor_width_bins)
    else:
        fl = np.asarray(floor)
    fl = np.maximum(fl, np.finfo(float).tiny)
    c = amp[1:-1]
    is_max = (c > amp[:-2]) & (c >= amp[2:]) & (c > min_snr * fl[1:-1])
    k = np.flatnonzero(is_max) + 1
    k = k[(freq[k] >= max(fmin, freq[1])) & (freq[k] <= hi)]
    if k.size > max_peaks:
        k = k[np.argsort(amp[k])[::-1][:max_peaks]]
    pk_freq, pk_amp = refine_peaks(amp, freq, k, spectrum.window, spectrum.resolution)
    order = np.argsort(pk_amp)[::-1]
    return PeakSet(freq=pk_freq[order], amplitude=pk_amp[order],
                   snr=(pk_amp / fl[k])[order], floor=fl[k][order],
                   resolution=float(spectrum.resolution))
