"""Identification of K and B (docs/model.md §7.3, §8 check 28) on the exact 2-DOF steady state.

Reference system (check 28, magnitudes of seed 001): M = 1.8 kg,
K = [[1.6e6, 2e4], [−3e4, 2.2e6]] N/m, B = [[800, 10], [−5, 700]] N s/m, two orthogonal
10 N excitations at 30/60/90/120 Hz. Responses come from the exact harmonic solution
``q̂ = (K + iΩB − Ω²M)⁻¹ f̂``, so without noise the identifier must invert it to rounding
(1e-6 relative asked; it reaches ~1e-12). With 5 % noise the tolerance of the issue is 5 %
on the direct terms and 2 % on the eigenvalues.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node.identification import (
    ExcitationRecord,
    HarmonicTest,
    IdentificationConfig,
    IdentificationError,
    IdentificationMethod,
    coefficients_message,
    harmonic_test_from_record,
    identify_coefficients,
    identify_records,
)
from fault_analyzer_node.identification_synthetic import steady_state_records
from rotorcm.errors import ParameterError
from rotorcm.messages import BEARING_COEFFICIENTS_TYPE
from rotorcm.typestore import deserialize, serialize

M = 1.8
K = np.array([[1.6e6, 2e4], [-3e4, 2.2e6]])
B = np.array([[800.0, 10.0], [-5.0, 700.0]])
FREQS = [30.0, 60.0, 90.0, 120.0]
#: docs/model.md §8 check 28: eigenvalues / 2π (Hz) and damping ratios
EIG_HZ = np.array([-35.40 + 145.86j, -30.92 + 173.18j])
ZETA = np.array([0.236, 0.176])
CFG = IdentificationConfig(mass_kg=M)


@pytest.fixture(scope="module")
def clean_records():
    return steady_state_records(M, K, B, FREQS)


@pytest.fixture(scope="module")
def noisy_records():
    return steady_state_records(M, K, B, FREQS, noise_rel=0.05,
                                rng=np.random.default_rng(20261213))


class TestExactRecovery:
    def test_noise_free_recovers_all_eight_coefficients(self, clean_records):
        """Check 28: K and B to ≤ 1e-6 relative, cross terms included."""
        r = identify_records(clean_records, CFG)
        assert_allclose(r.stiffness_n_per_m, K, rtol=1e-6, err_msg="K, check 28")
        assert_allclose(r.damping_n_s_per_m, B, rtol=1e-6, err_msg="B, check 28")
        assert r.relative_residual < 1e-9
        assert r.condition_number < 10.0
        assert r.n_tests == 8
        assert_allclose(r.excitation_frequencies_hz, FREQS, rtol=1e-9)

    def test_eigenvalues_match_check_28(self, clean_records):
        """Eigenvalues/2π = −35.40 ± 145.86i, −30.92 ± 173.18i Hz; ζ = 0.236, 0.176."""
        m = identify_records(clean_records, CFG).modal
        s = m.modal_eigenvalues / (2 * math.pi)
        assert_allclose(s.real, EIG_HZ.real, atol=0.005)  # spec rounds to 0.01 Hz
        assert_allclose(s.imag, EIG_HZ.imag, atol=0.005)
        assert_allclose(m.damping_ratios, ZETA, atol=6e-4)
        assert m.stable

    def test_one_frequency_two_directions_is_exact_closed_form(self):
        """Exactly determined case equals K + iΩB = G Q⁻¹ (docs/model.md §7.3 closed form)."""
        recs = steady_state_records(M, K, B, [90.0])
        tests = [harmonic_test_from_record(r.t_s, r.force_n, r.response_m, r.frequency_hz)[0]
                 for r in recs]
        om = 2 * math.pi * tests[0].frequency_hz
        q = np.column_stack([t.response_m for t in tests])
        g = np.column_stack([t.force_n for t in tests]) + om**2 * M * q
        z = g @ np.linalg.inv(q)
        r = identify_coefficients(tests, CFG)
        assert_allclose(r.stiffness_n_per_m, z.real, rtol=1e-9)
        assert_allclose(r.damping_n_s_per_m, z.imag / om, rtol=1e-9)
        assert np.all(np.isnan(r.stiffness_std_n_per_m))  # no redundancy, no error bar

    def test_per_frequency_scatter_vanishes_without_noise(self, clean_records):
        """Each frequency alone gives the same K, B: scatter ~ rounding."""
        r = identify_records(clean_records, CFG)
        assert r.per_frequency_stiffness_n_per_m.shape == (4, 2, 2)
        assert_allclose(r.per_frequency_stiffness_n_per_m, np.broadcast_to(K, (4, 2, 2)),
                        rtol=1e-6)
        assert np.all(r.stiffness_scatter_n_per_m < 1e-6 * np.abs(K).max())

    def test_arbitrary_force_directions_work(self):
        """Forces at ±45° (not along the axes) identify as well as orthogonal x/y ones."""
        om = 2 * math.pi * np.array([40.0, 80.0])
        tests = []
        for w in om:
            z = K + 1j * w * B - w**2 * M * np.eye(2)
            for f in (np.array([7.0, 7.0]), np.array([7.0, -7.0j])):
                tests.append(HarmonicTest(w / (2 * math.pi), f, np.linalg.solve(z, f)))
        r = identify_coefficients(tests, CFG)
        assert_allclose(r.stiffness_n_per_m, K, rtol=1e-9)
        assert_allclose(r.damping_n_s_per_m, B, rtol=1e-9)


class TestNoise:
    def test_direct_terms_within_5_percent(self, noisy_records):
        """5 % seeded noise: Kxx, Kyy, Bxx, Byy within 5 %; error bars cover the error."""
        r = identify_records(noisy_records, CFG)
        k, b = r.stiffness_n_per_m, r.damping_n_s_per_m
        for i in (0, 1):
            assert k[i, i] == pytest.approx(K[i, i], rel=0.05)
            assert b[i, i] == pytest.approx(B[i, i], rel=0.05)
            assert abs(k[i, i] - K[i, i]) < 5 * r.stiffness_std_n_per_m[i, i]
        assert not np.allclose(k, K, rtol=1e-6)  # the noise did reach the fit
        assert 1e-5 < r.relative_residual < 0.05

    def test_eigenvalues_within_2_percent(self, noisy_records):
        """Eigenvalues (complex) within 2 % of check 28 under 5 % noise."""
        s = identify_records(noisy_records, CFG).modal.modal_eigenvalues / (2 * math.pi)
        true = np.array([-35.3994 + 145.8569j, -30.9152 + 173.1846j])
        assert np.all(np.abs(s - true) / np.abs(true) < 0.02)

    def test_cross_terms_scatter_more_than_direct_terms(self, noisy_records):
        """Seed 001 observation: cross terms are weakly determined (relative scatter)."""
        r = identify_records(noisy_records, CFG)
        rel = r.stiffness_scatter_n_per_m / np.abs(K)
        assert min(rel[0, 1], rel[1, 0]) > 3 * max(rel[0, 0], rel[1, 1])


class TestTwoStep:
    def test_two_step_direct_terms_close_cross_terms_biased(self, clean_records):
        """Direct-first solution: direct terms within 0.1 % (bias of order |Kxy|/|Kxx|)."""
        cfg = IdentificationConfig(mass_kg=M, method=IdentificationMethod.TWO_STEP)
        r = identify_records(clean_records, cfg)
        assert_allclose(np.diag(r.stiffness_n_per_m), np.diag(K), rtol=1e-3)
        assert_allclose(np.diag(r.damping_n_s_per_m), np.diag(B), rtol=1e-3)
        assert_allclose(r.stiffness_n_per_m[[0, 1], [1, 0]], K[[0, 1], [1, 0]], rtol=5e-3)
        assert r.relative_residual > 1e-6  # biased: not the exact inverse
        assert r.method is IdentificationMethod.TWO_STEP


class TestIllPosed:
    def test_one_direction_only_raises(self, clean_records):
        """x excitation only (at all four frequencies): a clear error, not a number."""
        with pytest.raises(IdentificationError, match="one direction"):
            identify_records(clean_records[0::2], CFG)

    def test_single_test_raises(self, clean_records):
        with pytest.raises(IdentificationError, match="at least two tests"):
            identify_records(clean_records[:1], CFG)

    def test_zero_frequency_raises(self):
        with pytest.raises(IdentificationError, match="0 Hz"):
            HarmonicTest(0.0, [10.0, 0.0], [1e-6, 0.0])

    def test_too_few_cycles_raises_with_record_index(self, clean_records):
        r = clean_records[3]
        n = int(0.6 * r.t_s.size / 20)  # 0.6 of a 20-cycle record / 20 -> 0.6 cycles
        short = ExcitationRecord(r.t_s[:n], r.force_n[:, :n], r.response_m[:, :n],
                                 r.frequency_hz)
        with pytest.raises(IdentificationError, match=r"record 1 .*cycles"):
            identify_records([clean_records[0], short], CFG)

    def test_nan_raises(self, clean_records):
        r = clean_records[1]
        resp = r.response_m.copy()
        resp[1, 5] = np.nan
        bad = ExcitationRecord(r.t_s, r.force_n, resp, r.frequency_hz)
        with pytest.raises(IdentificationError, match="NaN"):
            identify_records([clean_records[0], bad], CFG)
        with pytest.raises(IdentificationError, match="finite complex"):
            HarmonicTest(30.0, [np.nan, 0.0], [1e-6, 0.0])

    def test_no_motion_raises(self):
        tests = [HarmonicTest(30.0, [10.0, 0.0], [0.0, 0.0]),
                 HarmonicTest(30.0, [0.0, 10.0], [0.0, 0.0])]
        with pytest.raises(IdentificationError, match="zero"):
            identify_coefficients(tests, CFG)

    def test_config_rejects_bad_values(self):
        with pytest.raises(ParameterError, match="mass_kg"):
            IdentificationConfig(mass_kg=0.0)
        with pytest.raises(ParameterError, match="min_force_independence"):
            IdentificationConfig(mass_kg=1.0, min_force_independence=0.0)
        with pytest.raises(ValueError, match="three_step"):
            IdentificationConfig(mass_kg=1.0, method="three_step")


def test_result_to_bearing_coefficients_message_roundtrip(clean_records):
    """BearingCoefficients carries K, B row-major and the eigen data through CDR."""
    r = identify_records(clean_records, CFG)
    msg = coefficients_message(r, stamp_ns=1_500_000_000, frame_id="test_head",
                               shaft_speed_hz=50.0)
    back = deserialize(serialize(msg, BEARING_COEFFICIENTS_TYPE), BEARING_COEFFICIENTS_TYPE)
    assert_allclose(back.stiffness_n_per_m, K.reshape(4), rtol=1e-6)
    assert_allclose(back.damping_n_s_per_m, B.reshape(4), rtol=1e-6)
    assert_allclose(back.eigenfrequencies_hz, [145.857, 173.185], atol=1e-3)
    assert back.stable and back.mass_kg == M
    d = r.as_dict()
    assert d["method"] == "one_step" and len(d["eigenvalues_hz"]) == 2
