"""Numba kernels of the ball-bearing rotor vs NumPy twins, docs/model.md §8 checks 7–9, DP5 order.

The integrator checks use the linear limit (linear bearing springs, no cubic term, no gravity),
whose exact solution is ``z(t) = expm(A t) z0``; the 5th-order claim is checked at fixed step
(error ratio 2⁵ on halving h), tolerance proportionality and dense output adaptively.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from rotor_sim_node import _kernels as K
from rotor_sim_node.ball_rotor import pack_params, static_equilibrium
from rotor_sim_node.params import SimParams

sys.path.insert(0, str(Path(__file__).parent))
import naive

FAULTS = dict(outer_waviness_pmax_m=1e-6, outer_waviness_p0_m=0.3e-6,
              inner_waviness_pmax_m=0.8e-6, inner_waviness_p0_m=0.1e-6, inner_waviness_order=9,
              ball_waviness_pmax_m=0.5e-6, ball_waviness_p0_m=0.1e-6, outer_spall_depth_m=2e-6,
              outer_spall_width_rad=0.6, inner_spall_depth_m=1e-6, inner_spall_width_rad=0.8,
              ball_spall_depth_m=1e-6, ball_spall_width_rad=1.0, shaft_speed_hz=23.0,
              eccentricity_m=1e-4)
VARIANTS = {
    "healthy": dict(eccentricity_m=0.0),
    "all_faults": FAULTS,
    "left_only": dict(FAULTS, faulty_bearing="left"),
    "symmetric": dict(FAULTS, symmetric=True),
    "variants": dict(FAULTS, ball_waviness_all_balls=True, ball_waviness_two_point=False,
                     inner_waviness_rotates=False, shaft_law="component_wise"),
    "skf6205": dict(FAULTS, n_balls=9, radial_gap_m=5e-6),
}


@pytest.mark.twin
@pytest.mark.parametrize("name", list(VARIANTS))
def test_rhs_matches_numpy_twin(name):
    """rhs_jit (recurrences, packed array) equals naive.rhs (explicit angles) to round-off."""
    prm = SimParams.from_preset("skf6205" if name == "skf6205" else "jis6306", **VARIANTS[name])
    rng = np.random.default_rng(7)
    shaft0, cage0, spin0 = 0.3, 1.1, 0.7
    p = pack_params(prm, shaft_angle_rad=shaft0, cage_angle_rad=cage0, spin_angle_rad=spin0)
    q = static_equilibrium(prm)
    dz, fb = np.empty(2 * q.size), np.empty(4)
    for _ in range(50):
        z = np.r_[q, np.zeros(q.size)] + rng.normal(0.0, 3e-6, 2 * q.size)
        t = rng.uniform(0.0, 0.1)
        K.rhs_jit(t, z, p, dz, fb)
        ref = naive.rhs(t, z, prm, shaft0=shaft0, cage0=cage0, spin0=spin0)
        assert_allclose(dz, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def _one_ball_params(**kw):
    base = dict(n_balls=3, radial_gap_m=0.0, eccentricity_m=0.0)
    base.update(kw)
    return SimParams.from_preset("jis6306", **base)


@pytest.mark.twin
def test_hertz_force_one_ball_check8():
    """docs/model.md §8 check 8: δ = 4 μm, Kb = 13.34e9 → Q = 106.7 N (3 balls, only the bottom
    loaded)."""
    p = pack_params(_one_ball_params())
    fx, fy = K.bearing_force_jit(p, K.P_HEADER, 0.0, -4e-6, 0.0, -math.pi / 2, 0.0)
    assert fy == pytest.approx(13.34e9 * (4e-6) ** 1.5, rel=1e-12)
    assert fy == pytest.approx(106.7, abs=0.05)
    assert abs(fx) < 1e-9 * fy


@pytest.mark.twin
def test_no_force_without_contact_and_smooth_onset_check9():
    """docs/model.md §8 check 9: Q = 0 for δ ≤ 0; dQ/dδ = 1.5 Kb √δ → 0 at contact onset."""
    gap = 10e-6
    p = pack_params(_one_ball_params(radial_gap_m=gap))
    for y in (0.0, -0.5 * gap, -gap):
        assert K.bearing_force_jit(p, K.P_HEADER, 0.0, y, 0.0, -math.pi / 2, 0.0) == (0.0, 0.0)
    slopes = []
    for d in (1e-9, 1e-11, 1e-13):
        f1 = K.bearing_force_jit(p, K.P_HEADER, 0.0, -gap - d, 0.0, -math.pi / 2, 0.0)[1]
        f2 = K.bearing_force_jit(p, K.P_HEADER, 0.0, -gap - 2 * d, 0.0, -math.pi / 2, 0.0)[1]
        slopes.append((f2 - f1) / d)
    assert slopes[0] > slopes[1] > slopes[2] > 0.0
    assert slopes[2] < 1.5 * 13.34e9 * math.sqrt(2e-13) * 1.01


@pytest.mark.twin
@pytest.mark.parametrize("j", range(8))
def test_ball_spacing_check7(j):
    """docs/model.md §8 check 7: balls are 2π/8 apart; pushing along θ_j loads ball j only."""
    gap, cage = 10e-6, 0.2
    p = pack_params(SimParams.from_preset("jis6306", radial_gap_m=gap))
    theta = cage + 2 * math.pi * j / 8
    fx, fy = K.bearing_force_jit(p, K.P_HEADER, 12e-6 * math.cos(theta), 12e-6 * math.sin(theta),
                                 0.0, cage, 0.0)
    assert math.atan2(-fy, -fx) == pytest.approx(math.remainder(theta, 2 * math.pi), abs=1e-12)
    assert math.hypot(fx, fy) == pytest.approx(13.34e9 * (2e-6) ** 1.5, rel=1e-9)


# ---- integrator -----------------------------------------------------------------------------
def _linear_params(**kw):
    base = dict(bearing_model="linear", cubic_stiffness_n_per_m3=0.0, gravity_m_per_s2=0.0,
                eccentricity_m=0.0)
    base.update(kw)
    return SimParams.from_preset("jis6306", **base)


def _system_matrix(prm):
    """A of ż = A z for the linear 6-DOF model (docs/model.md eq. 6 with F_b = −k_lin q)."""
    m, c, kk = naive.linear_matrices(prm)
    a_mat = np.zeros((12, 12))
    a_mat[:6, 6:] = np.eye(6)
    a_mat[6:, :6] = -np.linalg.solve(m, kk)
    a_mat[6:, 6:] = -np.linalg.solve(m, c)
    return a_mat


Z0 = np.array([3e-6, -2e-6, 1e-6, 0.5e-6, -1e-6, 0.0, 0.0, 1e-3, 0.0, -2e-3, 1e-3, 0.0])


def _run(prm, t_end, *, rtol, atol, max_step, h_start, n_samp, fixed=False):
    z = Z0.copy()
    p = pack_params(prm)
    atol_v = np.full(12, atol)
    out = np.empty((n_samp, 12))
    none = np.empty((0, 0))
    info = np.zeros(4)
    status = K.dp5_chunk_jit(z, p, t_end, h_start, 1e30 if fixed else rtol, atol_v, max_step,
                             10**8, n_samp, t_end / n_samp, np.empty(0), out, none, none,
                             np.empty((0, 12)), info)
    assert status == K.STATUS_OK
    return out, z, info


def _exact(prm, times):
    a_mat = _system_matrix(prm)
    return np.array([expm(a_mat * t) @ Z0 for t in times])


@pytest.mark.twin
def test_fixed_step_error_is_fifth_order():
    """Halving h divides the global error by ≈ 2⁵ (DP5 with local extrapolation) [2]."""
    prm = _linear_params()
    t_end = 0.01
    exact_end = _exact(prm, [t_end])[0]
    errs = []
    for n_steps in (200, 400, 800):
        h = t_end / n_steps
        _, z, info = _run(prm, t_end, rtol=0, atol=1e30, max_step=h, h_start=h, n_samp=1,
                          fixed=True)
        assert info[1] == n_steps and info[2] == 0
        errs.append(np.max(np.abs(z[:6] - exact_end[:6])))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 4.6) & (orders < 5.6)), orders


def test_error_proportional_to_tolerance_and_dense_output_accurate():
    """Adaptive: global error falls with the tolerance; dense samples as accurate as steps.

    Step-point error: runs ending at t_k (a chunk end is always a step end); dense error:
    997 samples not aligned with the steps, from one run.
    """
    prm = _linear_params()
    t_end, n_samp = 0.05, 997
    times = np.arange(n_samp) * t_end / n_samp
    exact = _exact(prm, times)
    ends = np.linspace(t_end / 20, t_end, 20)
    exact_ends = _exact(prm, ends)
    prev = math.inf
    for tol in (1e-5, 1e-7, 1e-9):
        kw = dict(rtol=tol, atol=tol * 1e-6, max_step=1.0, h_start=0.0)
        step_err = max(np.max(np.abs(_run(prm, te, n_samp=1, **kw)[1][:6] - ze[:6]))
                       for te, ze in zip(ends, exact_ends, strict=True))
        out, _, _ = _run(prm, t_end, n_samp=n_samp, **kw)
        dense_err = np.max(np.abs(out[:, :6] - exact[:, :6]))
        assert dense_err < 2.0 * step_err, (tol, dense_err, step_err)
        assert dense_err < 100 * tol * np.max(np.abs(Z0[:6])), (tol, dense_err)
        assert dense_err < 0.2 * prev
        prev = dense_err


@pytest.mark.twin
def test_kernel_matches_scipy_rk45_on_naive_rhs():
    """Short faulty run: the kernel and solve_ivp(RK45) on the NumPy twin agree."""
    prm = SimParams.from_preset("jis6306", **dict(FAULTS, shaft_speed_hz=30.0))
    q = static_equilibrium(prm)
    z0 = np.r_[q, np.zeros(6)]
    t_end, n_samp = 0.02, 200
    times = np.arange(n_samp) * t_end / n_samp
    atol = np.r_[np.full(6, 1e-13), np.full(6, 1e-10)]
    ref = solve_ivp(naive.make_rhs(prm), (0.0, t_end), z0, method="RK45", t_eval=times,
                    rtol=1e-10, atol=atol).y.T
    z = z0.copy()
    out = np.empty((n_samp, 12))
    none = np.empty((0, 0))
    status = K.dp5_chunk_jit(z, pack_params(prm), t_end, 0.0, 1e-10, atol, 1e-4, 10**8, n_samp,
                             t_end / n_samp, np.empty(0), out, none, none, np.empty((0, 12)),
                             np.zeros(4))
    assert status == K.STATUS_OK
    scale = np.max(np.abs(out[:, :6] - q), axis=0).max()
    assert np.max(np.abs(out[:, :6] - ref[:, :6])) < 1e-5 * scale


@pytest.mark.twin
def test_nonfinite_state_reports_status_not_exception():
    """A diverging state returns a status code (the wrapper raises)."""
    prm = _linear_params()
    z = np.full(12, np.nan)
    none = np.empty((0, 0))
    status = K.dp5_chunk_jit(z, pack_params(prm), 0.01, 1e-4, 1e-8, np.full(12, 1e-12), 1e-3,
                             10**6, 1, 0.01, np.empty(0), np.empty((1, 12)), none, none,
                             np.empty((0, 12)), np.zeros(4))
    assert status in (K.STATUS_NONFINITE, K.STATUS_STEP_TOO_SMALL)


@pytest.mark.twin
@pytest.mark.parametrize("n", [0, 1, 2, 7, 9, 64, 500])
def test_integer_power_of_the_cage_phasor(n):
    """cos/sin of n·θ from those of θ (waviness arguments without libm) to round-off."""
    theta = np.linspace(-7.0, 7.0, 101)
    got = np.array([K._cis_power(math.cos(t), math.sin(t), n) for t in theta])
    assert_allclose(got[:, 0], np.cos(n * theta), atol=4e-15 * max(n, 1))
    assert_allclose(got[:, 1], np.sin(n * theta), atol=4e-15 * max(n, 1))


@pytest.mark.twin
def test_small_angle_rotation_matches_libm():
    """Stage-angle increments: Taylor branch below 1/4 rad, libm above, both to 1 ulp-ish."""
    x = np.r_[-np.geomspace(0.3, 1e-12, 60), 0.0, np.geomspace(1e-12, 0.3, 60), 2.0, -5.0]
    got = np.array([K._small_cis(v) for v in x])
    assert_allclose(got[:, 0], np.cos(x), rtol=0, atol=2e-16)
    assert_allclose(got[:, 1], np.sin(x), rtol=3e-16, atol=0)
