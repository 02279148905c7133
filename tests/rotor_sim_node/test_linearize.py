"""Numerical linearization of the ball-bearing rotor against closed forms (docs/model.md §1.3,
§2.4).

Sources of the expected numbers: docs/model.md §8 check 10 (static journal sag under W = 196.7 N,
Kb = 13.34e9: γ0 = 0 / 10 / 20 μm → 4.00 / 15.60 / 26.01 μm with a ball at the bottom,
4.03 / 15.15 / 25.97 μm with two balls straddling), the Hertz ball stiffness
``dQ/dδ = 1.5 Kb δ^{1/2}`` (Harris ch. 3) and the linear 3-mass assembly of docs/model.md eq. (6).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rotor_sim_node.linearize import (
    ExcitedJournal,
    bearing_equilibrium,
    bearing_load_n,
    linearize_bearing,
    linearize_rotor,
    reference_coefficients,
)
from rotor_sim_node.params import SimParams
from rotorcm.errors import ParameterError

W = 196.7  # N, docs/model.md §2.4


def _params(**kw):
    return SimParams.from_preset("jis6306", eccentricity_m=0.0, **kw)


@pytest.mark.parametrize(("gap_um", "bottom_um", "straddle_um"),
                         [(0, 4.00, 4.03), (10, 15.60, 15.15), (20, 26.01, 25.97)])
def test_static_sag_matches_check_10(gap_um, bottom_um, straddle_um):
    """Journal sag with a ball at the bottom (cage 0) and two balls straddling (cage π/8)."""
    prm = _params(radial_gap_m=gap_um * 1e-6)
    assert bearing_load_n(prm) == pytest.approx(W, abs=0.05)
    _, y0 = bearing_equilibrium(prm, cage_angle_rad=0.0, load_n=W)
    _, y1 = bearing_equilibrium(prm, cage_angle_rad=math.pi / 8, load_n=W)
    assert -y0 * 1e6 == pytest.approx(bottom_um, abs=0.006), "check 10, ball at bottom"
    assert -y1 * 1e6 == pytest.approx(straddle_um, abs=0.006), "check 10, straddling"


def test_finite_differences_equal_hertz_stiffness():
    """K per phase = Σ 1.5 Kb δ_j^½ [[c², cs], [cs, s²]] over loaded balls (rtol 1e-5)."""
    prm = _params(radial_gap_m=5e-6)
    lin = linearize_bearing(prm, n_phases=5)
    b = prm.bearing
    for cage, (x, y), k_fd in zip(lin.cage_angles_rad, lin.journal_position_m,
                                  lin.per_phase_stiffness_n_per_m, strict=True):
        th = cage + 2 * math.pi * np.arange(b.n_balls) / b.n_balls
        c, s = np.cos(th), np.sin(th)
        d = np.maximum(x * c + y * s - b.radial_gap_m, 0.0)
        k = 1.5 * b.hertz_constant_n_per_m1_5 * np.sqrt(d)
        want = np.array([[np.sum(k * c * c), np.sum(k * c * s)],
                         [np.sum(k * c * s), np.sum(k * s * s)]])
        assert_allclose(k_fd, want, rtol=1e-5, atol=1e-6 * want.max())
    assert lin.load_n == pytest.approx(bearing_load_n(prm), rel=1e-9)
    assert np.all(lin.damping_n_s_per_m == 0.0)


def test_stiffness_falls_with_clearance_rises_with_load():
    """Trend: K_yy decreases with γ0 at fixed load and increases with the load."""
    kyy_gap = [linearize_bearing(_params(radial_gap_m=g), n_phases=8).stiffness_n_per_m[1, 1]
               for g in (0.0, 5e-6, 10e-6, 20e-6)]
    assert np.all(np.diff(kyy_gap) < 0), kyy_gap
    prm = _params(radial_gap_m=10e-6)
    kyy_load = [linearize_bearing(prm, n_phases=8, load_n=w).stiffness_n_per_m[1, 1]
                for w in (50.0, 100.0, 200.0, 400.0)]
    assert np.all(np.diff(kyy_load) > 0), kyy_load
    # gravity sets the load the same way
    k_g = linearize_bearing(_params(radial_gap_m=10e-6, gravity_m_per_s2=2 * 9.81),
                            n_phases=8).stiffness_n_per_m[1, 1]
    k_w = linearize_bearing(prm, n_phases=8, load_n=2 * bearing_load_n(prm)
                            ).stiffness_n_per_m[1, 1]
    assert k_g == pytest.approx(k_w, rel=1e-9)


def test_linear_rotor_assembly():
    """Linear bearing, k3 = 0: K, C equal the assembled matrices of docs/model.md eq. (6)."""
    prm = _params(bearing_model="linear", cubic_stiffness_n_per_m3=0.0)
    r = prm.rotor
    lin = linearize_rotor(prm, n_phases=2)
    k1, kl = r.shaft_stiffness_n_per_m, r.linear_bearing_stiffness_n_per_m
    want = np.zeros((6, 6))
    for a in (0, 1):
        want[a, a] = 2 * k1
        for j in (2, 4):
            want[a, j + a] = want[j + a, a] = -k1
            want[j + a, j + a] = k1 + kl
    assert_allclose(lin.stiffness_n_per_m, want, rtol=1e-6, atol=1e-3 * k1)
    assert_allclose(lin.damping_n_s_per_m, np.diag([r.disc_damping_n_s_per_m] * 2
                                                    + [r.journal_damping_n_s_per_m] * 4),
                    rtol=1e-8, atol=1e-6)
    assert_allclose(lin.mass_kg, [r.disc_mass_kg] * 2 + [r.journal_mass_kg] * 4)


def test_reference_coefficients_closed_form_symmetric_linear():
    """Symmetric linear model: Z(Ω) + Ω² m_b = k_l + iΩ c_b + k1 (1 − 2k1 / D_disc(Ω))."""
    prm = _params(bearing_model="linear", cubic_stiffness_n_per_m3=0.0, symmetric=True)
    r = prm.rotor
    f = 700.0
    ref = reference_coefficients(prm, [f], journal=ExcitedJournal.BOTH)
    om = 2 * math.pi * f
    k1 = r.shaft_stiffness_n_per_m
    d_disc = 2 * k1 + 1j * om * r.disc_damping_n_s_per_m - om**2 * r.disc_mass_kg
    z = (r.linear_bearing_stiffness_n_per_m + 1j * om * r.journal_damping_n_s_per_m
         + k1 * (1 - 2 * k1 / d_disc))
    assert_allclose(np.diag(ref.stiffness_n_per_m), [z.real] * 2, rtol=1e-6)
    assert_allclose(np.diag(ref.damping_n_s_per_m), [z.imag / om] * 2, rtol=1e-6)
    assert ref.mass_kg == r.journal_mass_kg


def test_bad_arguments():
    prm = _params()
    with pytest.raises(ParameterError, match="n_phases"):
        linearize_bearing(prm, n_phases=0)
    with pytest.raises(ParameterError, match="frequencies_hz"):
        reference_coefficients(prm, [0.0])
    with pytest.raises(ParameterError, match="journal"):
        reference_coefficients(_params(symmetric=True), [100.0], journal="left")
    with pytest.raises(ParameterError, match="params"):
        linearize_bearing("jis6306")


@pytest.fixture(scope="module")
def coeffs():
    """Gas-film coefficients on a coarse 24 × 4 grid at 64 and 256 steps per period."""
    from rotor_sim_node.gas_journal import GasJournalParams
    from rotor_sim_node.linearize import linearize_gas_film

    prm = GasJournalParams(n_theta=24, n_eta=4)
    return (linearize_gas_film(prm, [1.0, 240.0], steps_per_period=64),
            linearize_gas_film(prm, [240.0], steps_per_period=256))


class TestGasFilm:
    """Gas film K(Ω), B(Ω) by harmonic perturbation (docs/model.md §6)."""

    def test_low_frequency_limit_is_the_static_stiffness(self, coeffs):
        """Ω → 0: the dynamic stiffness tends to ∂F/∂x of the steady film (0.5 %)."""
        c, _ = coeffs
        assert_allclose(c.stiffness_n_per_m[0], c.static_stiffness_n_per_m, rtol=5e-3)
        k = c.static_stiffness_n_per_m
        # nearly centred journal (ε ≈ 0.02): isotropic direct terms, skew cross coupling
        assert c.eccentricity_ratio < 0.05
        assert k[0, 0] == pytest.approx(k[1, 1], rel=1e-3)
        assert k[0, 1] == pytest.approx(-k[1, 0], rel=5e-3)
        assert k[0, 0] > 0

    def test_film_stiffens_with_frequency_and_damps(self, coeffs):
        """Compressible film: direct K rises with Ω; direct B > 0, converged to 10 %."""
        c64, c256 = coeffs
        assert c64.stiffness_n_per_m[1, 0, 0] > c64.stiffness_n_per_m[0, 0, 0]
        b64, b256 = c64.damping_n_s_per_m[1], c256.damping_n_s_per_m[0]
        assert b256[0, 0] > 0 and b256[1, 1] > 0
        assert_allclose(np.diag(b64), np.diag(b256), rtol=0.10)
        assert_allclose(np.diag(c64.stiffness_n_per_m[1]), np.diag(c256.stiffness_n_per_m[0]),
                        rtol=0.05)


def test_gas_reference_with_a_rigid_sleeve_is_the_film():
    """Rotor excited, sleeve held by a very stiff elastomer: the identification reference
    equals the film's own K(Ω), B(Ω) averaged over the frequencies (1 %)."""
    from rotor_sim_node.gas_journal import GasJournalParams
    from rotor_sim_node.linearize import gas_reference_coefficients, linearize_gas_film

    prm = GasJournalParams(n_theta=24, n_eta=4, elastomer_stiffness_n_per_m=1e11,
                           sleeve_mass_kg=100.0)
    freqs = [200.0, 400.0]
    ref = gas_reference_coefficients(prm, freqs, target="rotor")
    film = linearize_gas_film(prm, freqs)
    assert ref.mass_kg == prm.half_rotor_mass_kg
    assert_allclose(np.diag(ref.stiffness_n_per_m),
                    np.diag(film.stiffness_n_per_m.mean(axis=0)), rtol=0.01)
    om = 2 * math.pi * np.asarray(freqs)
    b_ls = np.tensordot(om**2, film.damping_n_s_per_m, axes=(0, 0)) / np.sum(om**2)
    assert_allclose(np.diag(ref.damping_n_s_per_m), np.diag(b_ls), rtol=0.01)
    with pytest.raises(ParameterError, match="target"):
        gas_reference_coefficients(prm, freqs, target="disc")
