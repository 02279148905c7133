"""Tests of fault_analyzer_node.envelope on impact trains with known repetition rate."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node.envelope import fast_kurtogram, prewhiten, squared_envelope_spectrum
from fault_analyzer_node.peaks import find_peaks
from rotorcm.errors import SignalError

FS = 12000.0


def impacts(rate_hz=97.0, f_res=3000.0, n=int(2 * FS), noise=0.5, seed=0, tone=True,
            jitter=0.0):
    """Decaying 3 kHz ringing every 1/rate s (relative random jitter of the spacing, as from
    bearing slip), plus white noise and a strong 50 Hz tone."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    x = np.zeros(n)
    starts = np.cumsum(1.0 / rate_hz * (1 + jitter * rng.uniform(-1, 1, int(rate_hz * n / FS))))
    for t0 in starts[starts < n / FS]:
        m = t >= t0
        x[m] += np.exp(-(t[m] - t0) * 800) * np.sin(2 * np.pi * f_res * (t[m] - t0))
    x += noise * 0.3 * rng.standard_normal(n)
    if tone:
        x += 2.0 * np.sin(2 * np.pi * 50 * t)
    return x


def test_ses_of_kurtogram_band_shows_rate_and_harmonics():
    x = impacts()
    kg = fast_kurtogram(x, FS, max_level=5)
    assert kg.band_hz[0] <= 3000.0 <= kg.band_hz[1]
    assert kg.best_kurtosis > 1.0
    s = squared_envelope_spectrum(x, FS, band_hz=kg.band_hz)
    p = find_peaks(s, min_snr=8.0, fmax=450.0)
    got = np.sort(p.freq[:4])
    assert_allclose(got, [97.0, 194.0, 291.0, 388.0], atol=s.resolution)


def test_gaussian_noise_has_near_zero_spectral_kurtosis():
    x = np.random.default_rng(3).standard_normal(24000)
    kg = fast_kurtogram(x, FS, max_level=4)
    assert abs(kg.kurtosis[0][0]) < 0.1
    assert kg.best_kurtosis < 0.5


def test_prewhitening_flattens_spectrum_and_keeps_impacts():
    """CPW removes discrete lines; jittered (cyclostationary) impacts survive it."""
    x = impacts(tone=True, jitter=0.01)
    w = prewhiten(x)
    mag = np.abs(np.fft.rfft(w))[1:-1]
    assert_allclose(mag, mag[0], rtol=1e-6)
    s = squared_envelope_spectrum(x, FS, whiten=True)
    p = find_peaks(s, min_snr=5.0, fmax=450.0)
    assert np.min(np.abs(p.freq[:3] - 97.0)) < s.resolution


def test_ses_amplitude_of_am_signal():
    """x = (1 + m cos Ωt) cos ωt: |c|² = (1 + m cos Ωt)²; not normalised its Ω line = 2m."""
    t = np.arange(int(FS)) / FS
    m = 0.3
    x = (1 + m * np.cos(2 * np.pi * 20 * t)) * np.cos(2 * np.pi * 2000 * t)
    s = squared_envelope_spectrum(x, FS, band_hz=(1500.0, 2500.0), normalize=False)
    assert s.amplitude[np.argmin(np.abs(s.freq - 20))] == pytest.approx(2 * m, rel=1e-3)


def test_errors():
    with pytest.raises(SignalError, match="band_hz"):
        squared_envelope_spectrum(np.zeros(100), FS, band_hz=(5000.0, 7000.0))
    with pytest.raises(SignalError, match="at least 64"):
        fast_kurtogram(np.zeros(10), FS)


def test_envelope_views_equal_separate_calls():
    """One-FFT views == raw / whitened / kurtogram-band calls of the public functions."""
    from fault_analyzer_node.envelope import envelope_views

    x = impacts(jitter=0.01)
    views, kg = envelope_views(x, FS, max_level=5, min_bandwidth_hz=500.0)
    kg2 = fast_kurtogram(x, FS, max_level=5, min_bandwidth_hz=500.0)
    assert kg.band_hz == kg2.band_hz and kg.best_kurtosis == pytest.approx(kg2.best_kurtosis)
    want = {"raw": squared_envelope_spectrum(x, FS),
            "cpw": squared_envelope_spectrum(x, FS, whiten=True),
            "kurtogram": squared_envelope_spectrum(x, FS, band_hz=kg.band_hz)}
    for k, s in want.items():
        assert_allclose(views[k].amplitude, s.amplitude, rtol=1e-9, atol=1e-12)
    assert kg.band_hz[1] - kg.band_hz[0] >= 500.0


def test_record_edges_do_not_make_a_smooth_signal_impulsive():
    """A strong low-frequency tone of a non-integer number of periods (x(0) ≠ x(n−1): the FFT
    filters' periodic extension has a step) plus Gaussian noise is not impulsive: the
    edge taper and the smooth band edges keep every band's SK near the Gaussian 0 (the
    wrap step's transient gave the quiet bands SK 50–170 before)."""
    rng = np.random.default_rng(3)
    n = int(3 * FS)
    t = np.arange(n) / FS
    x = 100.0 * np.sin(2 * np.pi * 7.3 * t + 0.4) + 0.01 * rng.standard_normal(n)
    kg = fast_kurtogram(x, FS, max_level=6, min_bandwidth_hz=400.0)
    assert abs(kg.best_kurtosis) < 0.3
    # an impact train in the same record still stands out
    kg_imp = fast_kurtogram(x + 0.05 * impacts(noise=0.0, tone=False, n=n), FS, max_level=6,
                            min_bandwidth_hz=400.0)
    assert kg_imp.best_kurtosis > 1.5
