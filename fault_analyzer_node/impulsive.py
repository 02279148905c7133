"""Impulsiveness of a velocity or acceleration record: typed indicators of impacts.

A localized defect (a spall) is a loss of contact deflection over a short arc: each passage
starts and ends with a force discontinuity, so the record holds a train of impacts whose
spectrum falls only as ``1/f`` and whose band-passed signal is impulsive. Waviness is a
smooth profile: it modulates the contact forces sinusoidally and adds lines, not impacts.
The Hertzian entry and exit of the balls of a healthy loaded bearing with clearance are
continuous in force and in its slope (``Q ∝ δ^{3/2}``, docs/model.md §1.3), so they are far
less impulsive than a spall's steps, but they repeat at ``f_vc`` = BPFO.

Indicators (Randall & Antoni 2011 [1]_ §3; Antoni 2007 [2]_), all of the band of maximum
spectral kurtosis of the fast kurtogram (:func:`~fault_analyzer_node.envelope.fast_kurtogram`,
edge-tapered):

- ``spectral_kurtosis``: ``E|c|⁴/(E|c|²)² − 2`` of the band's complex envelope ``c``;
  0 for Gaussian noise, −1 for a sinusoid, ``2/d − 2`` for an on/off train of duty ``d``;
- ``kurtosis``: excess kurtosis of the real band-passed signal (0 Gaussian, −1.5 sine);
- ``crest_factor``: peak over RMS of the same signal (√2 sine, ≈ 4.5 Gaussian at 10⁵
  samples, large for impacts).

The envelope comb SNR (family energy of the squared envelope spectrum over the noise
expectation) is scored by :func:`~fault_analyzer_node.classify.score_defects`.

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520.
.. [2] J. Antoni, "Fast computation of the kurtogram for the detection of transient
   faults", Mech. Syst. Signal Process. 21 (2007) 108–124.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft

from fault_analyzer_node._input import as_float_array, check_rate
from fault_analyzer_node.envelope import (
    Kurtogram,
    fast_kurtogram,
    taper_alpha,
    tapered_spectrum,
)
from rotorcm.signals import Quantity

__all__ = [
    "BROAD_COMB_LINE_DB",
    "BROAD_COMB_MIN_HARMONICS",
    "SMOOTH_MODULATION_SK",
    "Impulsiveness",
    "impacts_shown",
    "measure_impulsiveness",
]

#: spectral kurtosis a carrier reaches when it is smoothly and fully modulated, without any
#: impact: ``2 E a⁴/(E a²)² − 2`` is 1.78 for ``a = (1 + cos ωt)(1 + cos Ωt)/2`` (a
#: defect-rate modulation inside a load-zone modulation) and 2 for Gaussian noise switched
#: on over half of each period (``2/d − 2``, duty ``d = 1/2``) (–). Above it SK alone shows
#: impacts; below it only a broad envelope comb does.
SMOOTH_MODULATION_SK = 2.0
#: harmonics of the defect rate with a squared-envelope line that show impacts (–): the
#: squared envelope of a sinusoidally modulated carrier, ``(1 + m cos ωt)²``, holds only ω and
#: 2ω, and a waviness of order N puts its lines at one harmonic (N·BSF = (N/2)·2BSF), while
#: impacts of duration τ put lines at every harmonic up to ≈ 1/τ (Randall & Antoni 2011 §3)
BROAD_COMB_MIN_HARMONICS = 3
#: a comb line is present when its band holds 4 times the floor's energy (dB): Rayleigh
#: noise in a 5-bin band exceeds it with p ≈ 0.003
BROAD_COMB_LINE_DB = 6.0


def impacts_shown(spectral_kurtosis: float, n_harmonics: int,
                  kurtosis: float | None = None) -> bool:
    """Whether the record shows impacts: SK above what smooth modulation reaches
    (:data:`SMOOTH_MODULATION_SK`), or an envelope comb with lines at
    :data:`BROAD_COMB_MIN_HARMONICS` or more harmonics of the defect rate
    (``n_harmonics``) in a band that is more peaked than Gaussian noise (excess
    ``kurtosis`` > 0 when given: impacts buried in noise raise it, a band dominated by a
    few discrete lines lowers it, a sine to −1.5; its envelope comb is the lines' beats)."""
    if spectral_kurtosis > SMOOTH_MODULATION_SK:
        return True
    peaked = kurtosis is None or kurtosis > 0.0
    return n_harmonics >= BROAD_COMB_MIN_HARMONICS and peaked


@dataclass(frozen=True, slots=True)
class Impulsiveness:
    """Impulsiveness indicators of one record (one channel).

    Attributes
    ----------
    quantity : Quantity
        Measured quantity (velocity or acceleration; displacement is accepted).
    spectral_kurtosis : float
        SK of the kurtogram band (–).
    kurtosis : float
        Excess kurtosis of the band-passed signal (–).
    crest_factor : float
        Peak / RMS of the band-passed signal (–).
    band_hz : (float, float)
        The kurtogram band (Hz).
    band_level_db : float
        RMS of the band-passed signal over the record's RMS (dB, ≤ 0): a band far below the
        record (beyond a sensor's dynamic range) holds what no sensor resolves, e.g. the
        numerical residue of a noise-free simulation, whose SK is not a measurement.
    """

    quantity: Quantity
    spectral_kurtosis: float
    kurtosis: float
    crest_factor: float
    band_hz: tuple[float, float]
    band_level_db: float = 0.0

    def factor(self, scale: float) -> float:
        """Impulsiveness factor ``1 − exp(−max(SK, 0)/scale)`` in [0, 1)."""
        return 1.0 - math.exp(-max(0.0, self.spectral_kurtosis) / scale)

    def text(self) -> str:
        """Evidence text."""
        lo, hi = self.band_hz
        return (f"{self.quantity.name.lower()} band {lo:.0f}-{hi:.0f} Hz: spectral kurtosis "
                f"{self.spectral_kurtosis:.2f}, kurtosis {self.kurtosis:.2f}, crest factor "
                f"{self.crest_factor:.1f}")


def measure_impulsiveness(x: np.ndarray, sample_rate_hz: float, *, quantity: Quantity,
                          kurtogram: Kurtogram | None = None, max_level: int = 6,
                          min_bandwidth_hz: float = 0.0) -> Impulsiveness:
    """Impulsiveness of a 1-D record in its band of maximum spectral kurtosis.

    Parameters
    ----------
    x : array_like, shape (n,)
    sample_rate_hz : float
        Sample rate (Hz).
    quantity : Quantity
    kurtogram : Kurtogram, optional
        The record's kurtogram when already computed (else :func:`fast_kurtogram` with
        ``max_level`` and ``min_bandwidth_hz``).

    Returns
    -------
    Impulsiveness

    Raises
    ------
    SignalError
        Fewer than 64 samples, NaN.
    """
    fs = check_rate(sample_rate_hz)
    xa = as_float_array(x, "x", ndim=(1,), min_samples=64).astype(np.float64)
    kg = kurtogram or fast_kurtogram(xa, fs, max_level=max_level,
                                     min_bandwidth_hz=min_bandwidth_hz)
    n = xa.size
    alpha = taper_alpha(n)
    spec = tapered_spectrum(xa)
    f = np.arange(spec.size) * fs / n
    lo, hi = kg.band_hz
    y = sfft.irfft(np.where((f >= lo) & (f <= hi), spec, 0.0), n)
    a = int(math.ceil(alpha / 2 * n))
    y = y[a : n - a] if 2 * a < n // 2 else y
    y = y - y.mean()
    var = float(np.mean(y * y))
    if var <= 0.0:
        return Impulsiveness(quantity, float(kg.best_kurtosis), 0.0, 0.0, kg.band_hz,
                             -math.inf)
    kurt = float(np.mean(y**4) / var**2 - 3.0)
    crest = float(np.max(np.abs(y)) / math.sqrt(var))
    total = float(np.var(xa))
    level = 10.0 * math.log10(var / total) if total > 0 else 0.0
    return Impulsiveness(quantity, float(kg.best_kurtosis), kurt, crest, kg.band_hz,
                         min(0.0, level))
