"""Steady gas film vs the exact limits of its own equation (docs/model.md §6.9).

Sources and tolerances:

- First-order small-ε solution (Ausman 1961 method, docs/model.md §6.9 item 1):
  ``W/(p_a L D) = (πε/2)|G|``, ``φ = arg G``, ``G = iΛ/(1+iΛ)[1 − tanh(kℓ)/(kℓ)]``,
  ``k = √(1+iΛ)``. Solved at ε = 0.005 on grids N_θ = 48 and 96 (Δη ≈ Δθ, doubled together)
  and Richardson-extrapolated (second-order scheme): tolerance 1e-3 relative in W/ε and 0.02°
  in φ, as docs/model.md §6.9 asks (observed: ≤ 4e-5 and ≤ 0.002°; the O(ε²) nonlinear part is
  ~1e-5 at ε = 0.005).
- Λ → 0 full 2π film (docs/model.md §6.9 item 2): infinitely long ``W̃ = πε/((2+ε²)√(1−ε²))``,
reached
  as ``2W(2ℓ) − W(ℓ)`` from ℓ = 4 and 8 (the end boundary layer has O(1) width, so the end
  deficit is exactly ∝ 1/ℓ up to e^{−2ℓ}); tolerance 0.5 % = grid error at N_θ = 72
  (observed 0.04–0.32 %). Short bearing ``W̃ = πε ℓ²/(6(1−ε²)^{3/2})``: relative error → 0 as
  O(ℓ²).
- Grid convergence (docs/model.md §6.9 item 3): observed order of W and φ between 1.8 and 2.2.

Raimondi–Boyd oil tables are deliberately not used (they assume cavitation).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from rotor_sim_node.gas_journal.errors import FilmSolverError
from rotor_sim_node.gas_journal.film import FilmSolver
from rotorcm.errors import ParameterError

#: docs/model.md §6.9 table: (Λ, L/D) -> (W/(p_a L D)/ε, φ in degrees)
MANUAL_TABLE = {
    (0.1, 0.5): (0.011901, 89.480), (0.1, 1.0): (0.037433, 88.376), (0.1, 2.0): (0.081212, 86.550),
    (1.0, 0.5): (0.118514, 84.818), (1.0, 1.0): (0.359892, 74.191), (1.0, 2.0): (0.693457, 59.137),
    (3.0, 0.5): (0.344211, 74.793), (3.0, 1.0): (0.851071, 49.957), (3.0, 2.0): (1.176816, 30.581),
    (10.0, 0.5): (0.877017, 48.119), (10.0, 1.0): (1.247064, 21.506),
    (10.0, 2.0): (1.390056, 12.545),
}

CASE_IDS = [f"L{a}-LD{b}" for a, b in MANUAL_TABLE]


def first_order(lam: float, ell: float) -> tuple[float, float]:
    """Small-ε solution of docs/model.md §6.9: (W/(p_a L D)/ε, φ in degrees)."""
    k = cmath.sqrt(1.0 + 1j * lam)
    g = 1j * lam / (1.0 + 1j * lam) * (1.0 - cmath.tanh(k * ell) / (k * ell))
    return 0.5 * math.pi * abs(g), math.degrees(cmath.phase(g))


def load_and_angle(lam: float, ell: float, eps: float, n_theta: int, n_eta: int,
                   tol: float = 1e-12) -> tuple[float, float]:
    """W/(p_a L D) and φ (deg) for H = 1 + ε cos θ (journal at X_j = −ε)."""
    s = FilmSolver(bearing_number=lam, length_to_diameter=ell, n_theta=n_theta, n_eta=n_eta)
    sol = s.steady(-eps, 0.0, tol=tol)
    return sol.load, math.degrees(sol.attitude_angle_rad(-eps, 0.0))


@pytest.mark.parametrize(("lam", "ell"), list(MANUAL_TABLE), ids=CASE_IDS)
def test_reference_formula_reproduces_spec_table(lam, ell):
    """The closed form used below reproduces the printed docs/model.md §6.9 table to its digits."""
    w, phi = first_order(lam, ell)
    assert w == pytest.approx(MANUAL_TABLE[lam, ell][0], abs=1e-6)
    assert phi == pytest.approx(MANUAL_TABLE[lam, ell][1], abs=1e-3)


@pytest.mark.parametrize(("lam", "ell"), list(MANUAL_TABLE), ids=CASE_IDS)
def test_small_eccentricity_matches_first_order_solution(lam, ell):
    """W/ε and φ at ε = 0.005, Richardson-extrapolated from N_θ = 48 and 96 (docs/model.md §6.9
    item 1)."""
    eps = 0.005
    n_eta = 2 * math.ceil(ell * 48 / (2 * math.pi))
    w1, p1 = load_and_angle(lam, ell, eps, 48, n_eta, tol=1e-11)
    w2, p2 = load_and_angle(lam, ell, eps, 96, 2 * n_eta, tol=1e-11)
    w_ex = (4 * w2 - w1) / 3 / eps
    p_ex = (4 * p2 - p1) / 3
    w_ref, p_ref = first_order(lam, ell)
    assert w_ex == pytest.approx(w_ref, rel=1e-3), f"Λ={lam}, L/D={ell} vs docs/model.md §6.9 W/ε"
    assert p_ex == pytest.approx(p_ref, abs=0.02), f"Λ={lam}, L/D={ell} vs docs/model.md §6.9 φ"
    # the unextrapolated fine grid is already within its (second-order) grid error
    assert abs(w2 / eps / w_ref - 1) < 4 * abs(w_ex / w_ref - 1) + 3e-3


@pytest.mark.parametrize(("eps", "w_ref"), [(0.2, 0.314350), (0.5, 0.806133), (0.8, 1.586663)])
def test_low_bearing_number_long_bearing_limit(eps, w_ref):
    """Λ → 0, ℓ → ∞: W/(Λ p_a L D) → πε/((2+ε²)√(1−ε²)), φ → 90° (docs/model.md §6.9 item 2)."""
    lam = 1e-3
    w = []
    for ell in (4.0, 8.0):
        s = FilmSolver(bearing_number=lam, length_to_diameter=ell, n_theta=72,
                       n_eta=round(2 * ell / 0.25))
        sol = s.steady(-eps, 0.0, sor_factor=1.9, tol=1e-13, max_sweeps=10**6)
        w.append(sol.load / lam)
        phi = math.degrees(sol.attitude_angle_rad(-eps, 0.0))
    assert w_ref == pytest.approx(eps * math.pi / ((2 + eps**2) * math.sqrt(1 - eps**2)), rel=1e-5)
    assert 2 * w[1] - w[0] == pytest.approx(w_ref, rel=5e-3)
    assert phi == pytest.approx(90.0, abs=0.3)


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_low_bearing_number_short_bearing_limit(eps):
    """Λ → 0, ℓ → 0: W/(Λ p_a L D) → πεℓ²/(6(1−ε²)^{3/2}) with an O(ℓ²) error (docs/model.md §6.9
    item 2)."""
    err = []
    for ell in (0.2, 0.1, 0.05):
        s = FilmSolver(bearing_number=1e-3, length_to_diameter=ell, n_theta=144, n_eta=8)
        sol = s.steady(-eps, 0.0, tol=1e-14, max_sweeps=10**6)
        ref = math.pi * eps * ell**2 / (6 * (1 - eps**2) ** 1.5)
        err.append(abs(sol.load / 1e-3 / ref - 1))
    assert err[2] < 0.01
    assert err[0] > 2.5 * err[1] > 2.5 * 2.5 * err[2] * 0.9  # ~4× per halving of ℓ


def test_grid_convergence_is_second_order():
    """Observed order log2((W₁−W₂)/(W₂−W₃)) ≈ 2 for Λ = 1, L/D = 1, ε = 0.5 (docs/model.md §6.9
    item 3).

    Measured: W order 2.02 and 2.01, φ order 1.99 and 2.00 (grids 36×12 … 288×96).
    """
    r = [load_and_angle(1.0, 1.0, 0.5, nt, ne, tol=1e-13) for nt, ne in ((36, 12), (72, 24),
                                                                          (144, 48))]
    w = [a for a, _ in r]
    phi = [b for _, b in r]
    order_w = math.log2((w[1] - w[0]) / (w[2] - w[1]))
    order_phi = math.log2((phi[1] - phi[0]) / (phi[2] - phi[1]))
    assert 1.8 < order_w < 2.2
    assert 1.8 < order_phi < 2.2


def test_centred_smooth_journal_carries_no_load():
    """At ε = 0 the smooth film stays ambient: P = 1, zero force."""
    s = FilmSolver(bearing_number=3.0, length_to_diameter=1.0, n_theta=36, n_eta=8)
    sol = s.steady(0.0, 0.0)
    np.testing.assert_allclose(sol.pressure, 1.0, atol=1e-12)
    assert abs(sol.force_x) + abs(sol.force_y) < 1e-12


def test_force_rotates_with_the_displacement():
    """Rotational symmetry of the smooth bore: same load and attitude for any direction."""
    s = FilmSolver(bearing_number=2.0, length_to_diameter=1.0, n_theta=48, n_eta=12)
    a = s.steady(0.3, 0.0)
    b = s.steady(0.0, 0.3)  # rotated by 90° = 12 grid cells
    assert b.force_x == pytest.approx(-a.force_y, rel=1e-8)
    assert b.force_y == pytest.approx(a.force_x, rel=1e-8)


def test_five_fold_waviness_gives_no_force_at_centre():
    """N = 5 waviness is 5-fold symmetric: the centred journal feels no net force."""
    s = FilmSolver(bearing_number=2.0, length_to_diameter=1.44, n_theta=80, n_eta=8,
                   circ_wave_number=5, circ_wave_ratio=0.1)
    sol = s.steady(0.0, 0.0)
    assert np.ptp(sol.pressure) > 1e-3  # the waves do pressurise the film
    assert math.hypot(sol.force_x, sol.force_y) < 1e-9


def test_transient_step_converges_to_steady_state():
    """Backward-Euler steps at a fixed position approach the steady field (∂τ → 0)."""
    s = FilmSolver(bearing_number=2.0, length_to_diameter=1.0, n_theta=36, n_eta=8)
    steady = s.steady(0.2, 0.1)
    p = np.ones(s.shape)
    h = s.thickness(0.2, 0.1)
    for _ in range(400):
        p = s.transient(p, h, 0.2, 0.1, 0.5, tol=1e-12, max_sweeps=10**5).pressure
    np.testing.assert_allclose(p, steady.pressure, atol=1e-8)


def test_squeeze_motion_raises_pressure():
    """Journal approaching the wall (H decreasing) pressurises the film (squeeze term of (7))."""
    s = FilmSolver(bearing_number=2.0, length_to_diameter=1.0, n_theta=36, n_eta=8)
    sol0 = s.steady(0.2, 0.0)
    sol1 = s.transient(sol0.pressure, sol0.thickness, 0.21, 0.0, 0.01)
    steady1 = s.steady(0.21, 0.0)
    assert sol1.force_x > steady1.force_x > sol0.force_x


def test_closed_film_and_bad_shapes_raise():
    """A journal beyond the clearance and a mis-shaped pressure field are errors."""
    s = FilmSolver(bearing_number=1.0, length_to_diameter=1.0, n_theta=24, n_eta=4)
    with pytest.raises(FilmSolverError, match="min H"):
        s.steady(1.0, 0.1)
    with pytest.raises(ParameterError, match="shape"):
        s.force(np.ones((3, 3)))
    with pytest.raises(ParameterError, match="bearing_number"):
        FilmSolver(bearing_number=0.0, length_to_diameter=1.0)
    with pytest.raises(FilmSolverError, match="not below"):
        s.steady(0.3, 0.0, max_sweeps=2)
