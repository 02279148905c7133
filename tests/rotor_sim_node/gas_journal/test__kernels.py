"""Numba kernels of the gas film vs plain NumPy twins (the naive references live here)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotor_sim_node.gas_journal import _kernels as K

#: kernel vs NumPy twin: `make check` also runs these with NUMBA_DISABLE_JIT=1
pytestmark = pytest.mark.twin


def naive_thickness(xj, yj, theta, wav):
    """H = 1 − X cos θ − Y sin θ − Δ/C_r (docs/model.md §6.2)."""
    return 1.0 - xj * np.cos(theta)[:, None] - yj * np.sin(theta)[:, None] - wav


def naive_residual(p, p_old, h, h_old, lam, dtau, dth, deta):
    """Residual LHS − RHS of docs/model.md §6.4 eq. (8) at the interior nodes (NumPy, periodic
    θ)."""
    s = p * p
    roll = np.roll
    h_t = (roll(h, -1, 0) - roll(h, 1, 0)) / (2 * dth)
    h_e = np.zeros_like(h)
    h_e[:, 1:-1] = (h[:, 2:] - h[:, :-2]) / (2 * deta)
    s_t = (roll(s, -1, 0) - roll(s, 1, 0)) / (2 * dth)
    s_tt = (roll(s, -1, 0) - 2 * s + roll(s, 1, 0)) / dth**2
    s_e = np.zeros_like(s)
    s_ee = np.zeros_like(s)
    s_e[:, 1:-1] = (s[:, 2:] - s[:, :-2]) / (2 * deta)
    s_ee[:, 1:-1] = (s[:, 2:] - 2 * s[:, 1:-1] + s[:, :-2]) / deta**2
    p_t = (roll(p, -1, 0) - roll(p, 1, 0)) / (2 * dth)
    lhs = 1.5 * h**2 * (h_t * s_t + h_e * s_e) + 0.5 * h**3 * (s_tt + s_ee)
    rhs = lam * (p * h_t + h * p_t) + 2 * lam * (h * (p - p_old) + p * (h - h_old)) / dtau
    return (lhs - rhs)[:, 1:-1]


@pytest.fixture
def grid():
    n_theta, n_eta, ell = 24, 6, 0.7
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    eta = -ell + 2 * ell * np.arange(n_eta + 1) / n_eta
    wav = np.zeros((n_theta, n_eta + 1))
    K.waviness_jit(n_theta, n_eta, ell, 3.0, 0.05, 4.0, 0.03, wav)
    return n_theta, n_eta, ell, theta, eta, wav


def test_waviness_field_matches_formula(grid):
    """Δ/C_r = a_c sin(Nθ) + a_a sin(k_a η) (docs/model.md §6.2)."""
    _, _, _, theta, eta, wav = grid
    want = 0.05 * np.sin(3 * theta)[:, None] + 0.03 * np.sin(4 * eta)[None, :]
    np.testing.assert_allclose(wav, want, atol=1e-15)


def test_thickness_matches_naive(grid):
    """film_thickness_jit equals the NumPy formula and returns its minimum."""
    _, _, _, theta, _, wav = grid
    h = np.empty_like(wav)
    hmin = K.film_thickness_jit(0.3, -0.2, np.cos(theta), np.sin(theta), wav, h)
    want = naive_thickness(0.3, -0.2, theta, wav)
    np.testing.assert_allclose(h, want, atol=1e-15)
    assert hmin == pytest.approx(want.min())


def test_sor_solution_satisfies_discrete_equation(grid):
    """After the sweeps converge, the NumPy residual of eq. (8) vanishes at every node."""
    n_theta, n_eta, ell, theta, _, wav = grid
    dth, deta = 2 * math.pi / n_theta, 2 * ell / n_eta
    h_old = naive_thickness(0.2, 0.1, theta, wav)
    h = naive_thickness(0.21, 0.09, theta, wav)
    p_old = 1.0 + 0.1 * np.cos(theta)[:, None] * (1 - (np.linspace(-1, 1, n_eta + 1)) ** 2)
    p = p_old.copy()
    coef = np.zeros((10, n_theta, n_eta + 1))
    lam, dtau = 2.0, 0.05
    sw = K.solve_film_jit(p, p_old, h, h_old, lam, 1 / dtau, dth, 1 / deta, 1.3, 1e-13, 10**5,
                          coef)
    assert sw > 0
    res = naive_residual(p, p_old, h, h_old, lam, dtau, dth, deta)
    assert np.max(np.abs(res)) < 1e-8
    np.testing.assert_array_equal(p[:, 0], 1.0)  # ends untouched (ambient)


def test_force_matches_naive_quadrature(grid):
    """Film force = (R/L)∬(P−1)(cos, sin) with trapezoid θ and Simpson η (n_eta even)."""
    n_theta, n_eta, ell, theta, eta, _ = grid
    p = 1.0 + np.outer(np.cos(theta - 0.4), np.cos(0.5 * np.pi * eta / ell))
    fx, fy = K.film_force_jit(p, np.cos(theta), np.sin(theta), 2 * math.pi / n_theta,
                              K.eta_weights(n_eta))
    w = np.ones(n_eta + 1)
    w[1:-1:2], w[2:-1:2] = 4, 2
    w *= (2 * ell / n_eta) / 3
    integ = (p - 1) @ w
    dth = 2 * math.pi / n_theta
    assert fx == pytest.approx(np.sum(integ * np.cos(theta)) * dth / (2 * ell), rel=1e-12)
    assert fy == pytest.approx(np.sum(integ * np.sin(theta)) * dth / (2 * ell), rel=1e-12)
    # analytic: π·cos(0.4)·(4ℓ/π)/(2ℓ) for fx (Simpson error O(Δη⁴))
    assert fx == pytest.approx(2 * math.cos(0.4), rel=2e-3)


def test_eta_weights_sum_to_one():
    """Axial weights times R/L integrate a constant to 1 (Simpson even, trapezoid odd)."""
    for n in (2, 5, 16, 17):
        assert K.eta_weights(n).sum() == pytest.approx(1.0, rel=1e-14)


def test_non_finite_input_returns_status_not_exception(grid):
    """A NaN coefficient gives status 0 from the sweeps (wrappers raise), never a crash."""
    n_theta, n_eta, *_ = grid
    p = np.ones((n_theta, n_eta + 1))
    coef = np.zeros((10, n_theta, n_eta + 1))
    coef[0] = -1.0
    coef[9] = -0.5
    coef[2] = np.nan
    assert K.sor_sweeps_jit(p, coef, 1.0, 1e-9, 10) == 0
