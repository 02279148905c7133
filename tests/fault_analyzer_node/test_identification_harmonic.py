"""Harmonic regression (docs/model.md §7.1, eq. 12) against signals with closed-form amplitudes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node.identification_harmonic import IdentificationError, fit_harmonic
from rotorcm.errors import ParameterError, RotorcmError

FS = 5000.0


def _signal(f_hz: float, *, t0: float = 0.0, duration: float = 0.5):
    t = t0 + np.arange(int(duration * FS)) / FS
    tau = t - t[0]
    w = 2 * math.pi * f_hz
    y = np.vstack([0.1 + 2.0 * np.sin(w * tau) + 3.0 * np.cos(w * tau),
                   1e-6 * np.cos(w * tau + 0.3)])
    return t, y


class TestFitHarmonic:
    def test_known_amplitudes_at_nominal_frequency(self):
        """Offset, sine and cosine terms and q = c − i s are recovered exactly (check 29)."""
        t, y = _signal(60.0, t0=12.5)
        fit = fit_harmonic(t, y, 60.0, refine=False)
        assert_allclose(fit.offset, [0.1, 0.0], atol=1e-12)
        assert_allclose(fit.sin_amplitude, [2.0, -1e-6 * math.sin(0.3)], rtol=1e-10, atol=1e-18)
        assert_allclose(fit.cos_amplitude, [3.0, 1e-6 * math.cos(0.3)], rtol=1e-10)
        q = fit.complex_amplitude
        assert_allclose(q[0], 3.0 - 2.0j, rtol=1e-12)
        # Re(q e^{iΩτ}) reproduces the signal: the seed's convention (docs/model.md §8 check 29)
        w = 2 * math.pi * 60.0
        recon = np.real(q[:, None] * np.exp(1j * w * (t - t[0])))
        assert_allclose(recon + fit.offset[:, None], y, atol=1e-10 * 3)
        assert fit.reference_time_s == t[0]
        assert fit.n_cycles == pytest.approx(30.0)

    def test_frequency_refined_from_off_nominal_start(self):
        """A nominal frequency 0.02 Hz off is refined to the true one, amplitudes exact."""
        f_true = 60.0123
        t, y = _signal(f_true)
        fit = fit_harmonic(t, y, 60.0)
        assert fit.frequency_hz == pytest.approx(f_true, rel=1e-10)
        assert fit.nominal_frequency_hz == 60.0
        assert_allclose(fit.complex_amplitude[0], 3.0 - 2.0j, rtol=1e-8)
        assert_allclose(fit.amplitude, [math.hypot(2, 3), 1e-6], rtol=1e-8)
        unrefined = fit_harmonic(t, y, 60.0, refine=False)
        assert abs(unrefined.complex_amplitude[0] - (3.0 - 2.0j)) > 1e-2  # phase drift

    def test_noise_unbiased_and_residual_is_noise_level(self):
        """With seeded white noise σ the amplitudes stay within 5σ·sqrt(2/n), RMS ≈ σ."""
        t, y = _signal(90.0)
        sigma = 0.05 * 3.0
        noisy = y[:1] + sigma * np.random.default_rng(7).standard_normal(y[:1].shape)
        fit = fit_harmonic(t, noisy, 90.0)
        bound = 5 * sigma * math.sqrt(2 / t.size)
        assert abs(fit.sin_amplitude[0] - 2.0) < bound
        assert abs(fit.cos_amplitude[0] - 3.0) < bound
        assert fit.residual_rms[0] == pytest.approx(sigma, rel=0.05)

    def test_constant_channel_is_zero_amplitude(self):
        """A channel without excitation (zero force) gives zero amplitude, no error."""
        t, y = _signal(30.0)
        y[1] = 0.0
        fit = fit_harmonic(t, y, 30.0)
        assert fit.amplitude[1] == 0.0

    @pytest.mark.parametrize(
        ("freq", "match"),
        [(0.0, "> 0 Hz"), (-5.0, "> 0 Hz"), (math.nan, "> 0 Hz"), (2100.0, "sample rate"),
         (5.0, "cycles")],
        ids=["zero", "negative", "nan", "above-0.4fs", "too-few-cycles"],
    )
    def test_ill_posed_frequency_raises(self, freq, match):
        """Zero, negative, NaN or too high frequency, or < 5 cycles: a clear error."""
        t, y = _signal(60.0, duration=0.5)
        with pytest.raises(IdentificationError, match=match):
            fit_harmonic(t, y, freq)

    def test_bad_records_raise(self):
        """NaN samples, shape mismatch, non-increasing time are RotorcmErrors."""
        t, y = _signal(60.0)
        bad = y.copy()
        bad[0, 10] = np.nan
        with pytest.raises(IdentificationError, match="NaN"):
            fit_harmonic(t, bad, 60.0)
        with pytest.raises(IdentificationError, match=r"shape|n = len"):
            fit_harmonic(t[:-1], y, 60.0)
        with pytest.raises(IdentificationError, match="increasing"):
            fit_harmonic(t[::-1], y, 60.0)
        with pytest.raises(IdentificationError, match="at least 8"):
            fit_harmonic(t[:4], y[:, :4], 60.0)
        with pytest.raises(ParameterError, match="min_cycles"):
            fit_harmonic(t, y, 60.0, min_cycles=0.5)
        assert issubclass(IdentificationError, RotorcmError)

    def test_no_harmonic_refinement_fails_cleanly(self):
        """Pure noise has no clear harmonic: either a clear error or a fit near zero."""
        t, _ = _signal(60.0)
        y = np.random.default_rng(3).standard_normal(t.size)
        try:
            fit = fit_harmonic(t, y, 60.0)
        except IdentificationError as exc:
            assert "harmonic" in str(exc)
        else:
            assert fit.amplitude[0] < 5 * math.sqrt(2 / t.size)
