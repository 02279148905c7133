"""fault_analyzer_node.identification_synthetic: exact steady state of the linear 2-DOF model."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.identification_synthetic import steady_state_records
from rotorcm.errors import ParameterError

M = 2.0
K = np.array([[4.0e6, 0.5e6], [-0.3e6, 6.0e6]])
B = np.array([[300.0, 20.0], [10.0, 500.0]])


def _phasor(x: np.ndarray, t: np.ndarray, om: float) -> np.ndarray:
    """Complex amplitude of a signal over whole periods: 2/N sum x e^{-i om t}."""
    return 2.0 / t.size * (x * np.exp(-1j * om * (t - t[0]))).sum(axis=-1)


def test_every_record_solves_the_equation_of_motion():
    """(K + iΩB − Ω²M) q̂ = f̂ for the response and force read back from the samples."""
    freqs = [125.0, 250.0]  # whole samples per period at 8 kHz
    recs = steady_state_records(M, K, B, freqs, force_amplitude_n=15.0, sample_rate_hz=8000.0)
    assert [r.frequency_hz for r in recs] == [125.0, 125.0, 250.0, 250.0]  # x then y
    for i, r in enumerate(recs):
        om = 2 * np.pi * r.frequency_hz
        assert r.t_s.size == round(20.0 * 8000.0 / r.frequency_hz)
        q_hat, f_hat = _phasor(r.response_m, r.t_s, om), _phasor(r.force_n, r.t_s, om)
        np.testing.assert_allclose(np.abs(f_hat), [15.0, 0.0] if i % 2 == 0 else [0.0, 15.0],
                                   atol=1e-9)
        z = K + 1j * om * B - om**2 * M * np.eye(2)
        np.testing.assert_allclose(z @ q_hat, f_hat, atol=1e-6 * 15.0)


def test_noise_is_relative_and_needs_a_seeded_generator():
    clean = steady_state_records(M, K, B, [100.0])
    noisy = steady_state_records(M, K, B, [100.0], noise_rel=0.01,
                                 rng=np.random.default_rng(4))
    again = steady_state_records(M, K, B, [100.0], noise_rel=0.01,
                                 rng=np.random.default_rng(4))
    np.testing.assert_array_equal(noisy[0].response_m, again[0].response_m)
    e = noisy[0].force_n - clean[0].force_n
    assert np.std(e) == pytest.approx(0.01 * 10.0, rel=0.1)
    with pytest.raises(ParameterError, match="rng"):
        steady_state_records(M, K, B, [100.0], noise_rel=0.01)


@pytest.mark.parametrize(("kw", "name"), [
    ({"mass_kg": 0.0}, "mass_kg"), ({"frequencies_hz": [50.0, -1.0]}, "frequencies_hz"),
    ({"force_amplitude_n": 0.0}, "force_amplitude_n"), ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
    ({"noise_rel": -0.1}, "noise_rel")])
def test_invalid_parameters_are_named(kw, name):
    args = {"mass_kg": M, "stiffness_n_per_m": K, "damping_n_s_per_m": B,
            "frequencies_hz": [50.0], **kw}
    with pytest.raises(ParameterError, match=name):
        steady_state_records(**args)
