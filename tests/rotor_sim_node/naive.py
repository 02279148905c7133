"""NumPy twins of the kernels in ``rotor_sim_node/_kernels.py`` (reference implementations).

Written the straightforward way, from :class:`rotor_sim_node.params.SimParams` directly (not
from the packed parameter array) and with every ball angle computed explicitly, so they check
the packing, the trigonometric recurrences and the equations of docs/model.md §1.3–1.5 and §2.2.
``bench/sim_speed.py`` uses :func:`rhs` as the "what a user would otherwise write" baseline.
"""

from __future__ import annotations

import math

import numpy as np

from rotor_sim_node.params import BearingModel, BearingSide, ShaftLaw, SimParams

__all__ = ["bearing_force", "make_rhs", "rhs", "shaft_force"]


def _angles(params: SimParams, t: float, shaft0: float, cage0: float | None, spin0: float):
    omega = 2.0 * math.pi * params.speed.shaft_speed_hz
    b = params.bearing
    if cage0 is None:
        cage0 = params.rotor.cage_initial_angle_rad
    return (shaft0 + omega * t, cage0 + b.cage_ratio * omega * t,
            spin0 + b.ball_spin_ratio * omega * t)


def bearing_force(params: SimParams, x: float, y: float, shaft: float, cage: float,
                  spin: float, *, faulty: bool = True) -> tuple[float, float]:
    """Force of one bearing on its journal (N), docs/model.md eqs. (1)–(4), vectorised over
    balls."""
    b, f = params.bearing, params.faults
    if params.rotor.bearing_model is BearingModel.LINEAR:
        k = params.rotor.linear_bearing_stiffness_n_per_m
        return -k * x, -k * y
    nb = b.n_balls
    j = np.arange(nb)
    theta = cage + 2.0 * np.pi * j / nb
    delta = x * np.cos(theta) + y * np.sin(theta) - b.radial_gap_m
    if faulty:
        delta += f.outer_waviness_p0_m + f.outer_waviness_pmax_m * np.cos(
            f.outer_waviness_order * theta + f.outer_waviness_phase_rad)
        race = theta - shaft if f.inner_waviness_rotates else theta
        delta += f.inner_waviness_p0_m + f.inner_waviness_pmax_m * np.cos(
            f.inner_waviness_order * race + f.inner_waviness_phase_rad)
        if f.ball_waviness_all_balls:
            phases = np.random.default_rng(f.ball_waviness_seed).uniform(0.0, 2 * np.pi, nb)
            wavy = np.ones(nb, dtype=bool)
        else:
            phases = np.zeros(nb)
            wavy = j == 0
        psi = spin + phases
        nbw, ph = f.ball_waviness_order, f.ball_waviness_phase_rad
        if f.ball_waviness_two_point:
            ball = (2.0 * f.ball_waviness_p0_m + f.ball_waviness_pmax_m
                    * (np.cos(nbw * psi + ph) + np.cos(nbw * (psi + np.pi) + ph)))
        else:
            ball = f.ball_waviness_p0_m + f.ball_waviness_pmax_m * np.cos(nbw * psi + ph)
        delta += np.where(wavy, ball, 0.0)
        # spalls: deflection loss inside the spall arc
        in_outer = np.cos(theta - f.outer_spall_angle_rad) > math.cos(
            f.outer_spall_width_rad / 2)
        delta -= np.where(in_outer, f.outer_spall_depth_m, 0.0)
        in_inner = np.cos(theta - shaft - f.inner_spall_angle_rad) > math.cos(
            f.inner_spall_width_rad / 2)
        delta -= np.where(in_inner, f.inner_spall_depth_m, 0.0)
        cb = math.cos(spin - f.ball_spall_angle_rad)
        hit = abs(cb) > math.cos(f.ball_spall_width_rad / 2)
        delta -= np.where((j == 0) & hit, f.ball_spall_depth_m, 0.0)
    q = b.hertz_constant_n_per_m1_5 * np.maximum(delta, 0.0) ** 1.5
    return float(-np.sum(q * np.cos(theta))), float(-np.sum(q * np.sin(theta)))


def shaft_force(params: SimParams, dx: float, dy: float) -> tuple[float, float]:
    """Restoring force of one shaft half, docs/model.md eq. (5a)/(5b) (N)."""
    k1, k3 = params.rotor.shaft_stiffness_n_per_m, params.rotor.cubic_stiffness_n_per_m3
    if params.rotor.shaft_law is ShaftLaw.ISOTROPIC:
        k = k1 + k3 * (dx * dx + dy * dy)
        return k * dx, k * dy
    return k1 * dx + k3 * dx**3, k1 * dy + k3 * dy**3


def rhs(t: float, z: np.ndarray, params: SimParams, *, shaft0: float = 0.0,
        cage0: float | None = None, spin0: float = 0.0) -> np.ndarray:
    """dz/dt of docs/model.md eq. (6) in first-order form (§2.3); 12 or 8 (symmetric) states."""
    r, u = params.rotor, params.unbalance
    shaft, cage, spin = _angles(params, t, shaft0, cage0, spin0)
    omega = 2.0 * math.pi * params.speed.shaft_speed_hz
    fu = r.disc_mass_kg * u.eccentricity_m * omega**2
    fux = fu * math.cos(shaft + u.unbalance_phase_rad)
    fuy = fu * math.sin(shaft + u.unbalance_phase_rad)
    md, mb, cd, cb, g = (r.disc_mass_kg, r.journal_mass_kg, r.disc_damping_n_s_per_m,
                         r.journal_damping_n_s_per_m, r.gravity_m_per_s2)
    side = params.faults.faulty_bearing
    if r.symmetric:
        xd, yd, xb, yb, vxd, vyd, vxb, vyb = z
        fx, fy = shaft_force(params, xd - xb, yd - yb)
        bx, by = bearing_force(params, xb, yb, shaft, cage, spin)
        return np.array([vxd, vyd, vxb, vyb,
                         (fux - cd * vxd - 2 * fx) / md, (fuy - cd * vyd - 2 * fy) / md - g,
                         (bx - cb * vxb + fx) / mb, (by - cb * vyb + fy) / mb - g])
    q, v = z[:6], z[6:]
    fl = shaft_force(params, q[0] - q[2], q[1] - q[3])
    fr = shaft_force(params, q[0] - q[4], q[1] - q[5])
    bl = bearing_force(params, q[2], q[3], shaft, cage, spin,
                       faulty=side in (BearingSide.BOTH, BearingSide.LEFT))
    br = bearing_force(params, q[4], q[5], shaft, cage, spin,
                       faulty=side in (BearingSide.BOTH, BearingSide.RIGHT))
    acc = np.array([
        (fux - cd * v[0] - fl[0] - fr[0]) / md,
        (fuy - cd * v[1] - fl[1] - fr[1]) / md - g,
        (bl[0] - cb * v[2] + fl[0]) / mb,
        (bl[1] - cb * v[3] + fl[1]) / mb - g,
        (br[0] - cb * v[4] + fr[0]) / mb,
        (br[1] - cb * v[5] + fr[1]) / mb - g,
    ])
    return np.concatenate([v, acc])


def make_rhs(params: SimParams):
    """``f(t, z)`` closure for :func:`scipy.integrate.solve_ivp`."""
    def f(t: float, z: np.ndarray) -> np.ndarray:
        return rhs(t, z, params)
    return f


def linear_matrices(params: SimParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of the linear 6-DOF model, q = [x_d, y_d, x_L, y_L, x_R, y_R] (docs/model.md eq. 6
    with linear shaft halves k1 and linear bearings F_b = −k_lin q), written out by hand."""
    r = params.rotor
    k1, kl = r.shaft_stiffness_n_per_m, r.linear_bearing_stiffness_n_per_m
    m = np.diag([r.disc_mass_kg] * 2 + [r.journal_mass_kg] * 4)
    c = np.diag([r.disc_damping_n_s_per_m] * 2 + [r.journal_damping_n_s_per_m] * 4)
    kk = np.zeros((6, 6))
    for a in (0, 1):
        kk[a, a] = 2 * k1
        for j in (2 + a, 4 + a):
            kk[a, j] = kk[j, a] = -k1
            kk[j, j] = k1 + kl
    return m, c, kk
