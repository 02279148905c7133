"""Streaming gas journal model: equilibrium, interface, chunking, unbalance response, rub path.

Coarse grids (36×8) keep these fast; the physics of the film itself is checked in
``test_film.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.gas_journal.errors import FilmSolverError, RubError
from rotor_sim_node.gas_journal.film import FilmSolver
from rotor_sim_node.gas_journal.model import CHANNEL_NAMES, GasJournalModel, static_equilibrium
from rotor_sim_node.gas_journal.params import GasJournalParams, TimeScheme
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity

COARSE = {"n_theta": 36, "n_eta": 8}


@pytest.fixture(scope="module")
def base():
    return GasJournalParams(half_rotor_mass_kg=0.12, **COARSE)


def test_static_equilibrium_balances_load_and_spring(base):
    """Film force = m_s g along +y (the load direction), sleeve deflection = f_g/k."""
    eq = static_equilibrium(base)
    xs, ys, xb, yb = eq.state
    cr = base.clearance_m
    sol = FilmSolver.from_params(base).steady((xs - xb) / cr, (ys - yb) / cr)
    load = base.half_rotor_mass_kg * base.gravity_m_s2
    assert sol.force_x * base.force_scale_n == pytest.approx(0.0, abs=1e-6 * load)
    assert sol.force_y * base.force_scale_n == pytest.approx(load, rel=1e-6)
    assert yb == pytest.approx(load / base.elastomer_stiffness_n_per_m, rel=1e-6)
    assert ys > yb > 0  # seed convention: Y_s > 0 at equilibrium (y along the load)
    assert 0 < eq.eccentricity_ratio < 0.1
    assert 0 < math.degrees(eq.attitude_angle_rad) < 90


def test_equilibrium_is_a_fixed_point_without_unbalance(base):
    """No unbalance, start at equilibrium: the state stays put (the film is already steady)."""
    m = GasJournalModel(base.with_updates(unbalance_m=0.0))
    z0 = m.state
    m.advance(400)
    assert np.max(np.abs(m.state[:4] - z0[:4])) < 1e-4 * base.clearance_m


def test_chunk_interface_matches_simulator(base):
    """advance(n) -> SimChunk: shapes, names, sample rate, keyphasor at τ = 2πn, records."""
    m = GasJournalModel(base)
    spr = base.steps_per_revolution
    c = m.advance(3 * spr)
    assert c.channel_names == CHANNEL_NAMES == ("rotor_x", "rotor_y", "sleeve_x", "sleeve_y")
    assert c.displacement.shape == c.velocity.shape == (4, 3 * spr)
    assert c.sample_rate_hz == pytest.approx(spr * base.speed_rad_s / (2 * math.pi))
    np.testing.assert_allclose(np.diff(c.keyphasor_s), 2 * math.pi / base.speed_rad_s)
    assert c.keyphasor_s[0] == 0.0 and c.first_revolution_index == 0
    np.testing.assert_allclose(c.keyphasor_states[:, :4], c.displacement[:, ::spr].T)
    c2 = m.advance(spr // 2)
    assert c2.first_sample_index == 3 * spr and c2.first_revolution_index == 3
    disp, vel, shaft = chunk_to_records(c, start_ns=10**9)
    assert disp.quantity is Quantity.DISPLACEMENT and vel.unit == "m/s"
    assert disp.channel_names == CHANNEL_NAMES
    assert shaft.keyphasor_ns.size == 3 and shaft.first_revolution_index == 0


def test_chunking_does_not_change_the_result(base):
    """advance(a) + advance(b) gives exactly the samples of advance(a + b)."""
    a = GasJournalModel(base)
    whole = a.advance(500)
    b = GasJournalModel(base)
    parts = np.hstack([b.advance(n).displacement for n in (130, 1, 369)])
    np.testing.assert_array_equal(parts, whole.displacement)
    np.testing.assert_array_equal(a.state, b.state)


def test_velocity_is_the_derivative_of_displacement(base):
    """Output velocity (m/s) matches the central difference of the displacement."""
    c = GasJournalModel(base).advance(600)
    dt = 1.0 / c.sample_rate_hz
    num = (c.displacement[:, 2:] - c.displacement[:, :-2]) / (2 * dt)
    scale = np.max(np.abs(c.velocity))
    assert np.max(np.abs(num - c.velocity[:, 1:-1])) < 0.02 * scale


def test_unbalance_response_is_linear_in_eccentricity(base):
    """Small unbalance, start at equilibrium: x(2e) − x_eq = 2 (x(e) − x_eq) within 1 %."""
    spr = base.steps_per_revolution
    resp = []
    for e in (0.1e-6, 0.2e-6):
        m = GasJournalModel(base.with_updates(unbalance_m=e, sor_tolerance=1e-10))
        eq = m.state
        c = m.advance(30 * spr)
        resp.append(c.displacement - eq[:4, None])
    assert np.max(np.abs(resp[1] - 2 * resp[0])) < 0.01 * np.max(np.abs(resp[1]))
    assert np.max(np.abs(resp[1])) > 1e-3 * base.clearance_m  # a real response


def test_schemes_agree_and_converge_in_time_step(base):
    """20 revolutions from equilibrium (transient + unbalance response):

    - Verlet (default) and RK4 at Δτ = 2π/200 agree within 3 % (they share the
      backward-Euler film, the first-order part of the scheme);
    - halving Δτ (200 → 400 → 800 steps/rev) shrinks the change by ≈ 2: first order.
    """
    spr = base.steps_per_revolution
    resp = {}
    for key, upd in (("rk4", {"scheme": TimeScheme.RK4}), (1, {}),
                     (2, {"steps_per_revolution": 2 * spr}),
                     (4, {"steps_per_revolution": 4 * spr})):
        m = GasJournalModel(base.with_updates(sor_tolerance=1e-10, **upd))
        eq = m.state
        c = m.advance(20 * m.params.steps_per_revolution + 1)
        stride = m.params.steps_per_revolution // spr
        resp[key] = (c.displacement - eq[:4, None])[:, ::stride]
    scale = np.max(np.abs(resp[1]))
    assert np.max(np.abs(resp[1] - resp["rk4"])) < 0.03 * scale
    d1 = np.max(np.abs(resp[1] - resp[2]))
    d2 = np.max(np.abs(resp[2] - resp[4]))
    assert 1.5 < d1 / d2 < 2.6


def test_literal_seed_step_is_unstable_for_light_rotor():
    """Documented: the seed's Taylor step at Δτ = 2π/200 diverges for m_s = 0.05 kg (a rub
    is reported, no NaN); velocity Verlet with the same cost stays on the film."""
    p = GasJournalParams(half_rotor_mass_kg=0.05, **COARSE)
    seed = GasJournalModel(p.with_updates(scheme=TimeScheme.SEED_TAYLOR))
    with pytest.raises(RubError, match="rub at t"):
        for _ in range(40):
            seed.advance(200)
    assert np.all(np.isfinite(seed.state))
    verlet = GasJournalModel(p)
    verlet.advance(40 * 200)
    assert np.max(np.abs(verlet.state[:2] - verlet.state[2:4])) < 0.1 * p.clearance_m


def test_rub_is_rejected_with_clear_error_and_state_kept(base):
    """A violent kick towards the wall closes the film: RubError names time and h/C_r, the
    state stays finite and inside the clearance, and the model does not continue silently."""
    m = GasJournalModel(base)
    z = m.state
    z[1] = z[3] + 0.8 * base.clearance_m  # journal at ε = 0.8 along the load ...
    z[5] = 1.0 * base.clearance_m * base.speed_rad_s  # ... moving at C_r per radian
    m.reset(state=z)
    with pytest.raises(RubError, match="rub at t") as info:
        m.advance(400)
    assert info.value.min_film_ratio <= base.rub_film_ratio
    assert info.value.time_s > 0
    z = m.state
    assert np.all(np.isfinite(z))
    assert math.hypot(z[0] - z[2], z[1] - z[3]) < base.clearance_m
    with pytest.raises(RubError):
        m.advance(400)


def test_overload_is_rejected_at_equilibrium():
    """A gross static overload is a clear error at the start (rub or failed equilibrium)."""
    p = GasJournalParams(half_rotor_mass_kg=5.0, gravity_m_s2=500.0, **COARSE)
    with pytest.raises((RubError, FilmSolverError), match=r"rub_film_ratio|static load"):
        GasJournalModel(p)


def test_parameter_update_continues_from_state(base):
    """update() keeps state, sample index and keyphasor phase; a mass change takes effect."""
    m = GasJournalModel(base)
    m.advance(250)
    z = m.state
    m.update(half_rotor_mass_kg=0.15)
    np.testing.assert_array_equal(m.state, z)
    c = m.advance(200)
    assert c.first_sample_index == 250
    assert c.keyphasor_s.size == 1 and c.first_revolution_index == 2
    assert m.params.half_rotor_mass_kg == 0.15
    m.update(n_theta=40)  # new grid: film re-solved at the current position
    assert m.pressure.shape == (40, 9)


def test_reset_and_input_errors(base):
    """reset() returns to equilibrium at sample 0; bad inputs raise ParameterError."""
    m = GasJournalModel(base)
    z0 = m.state
    m.advance(100)
    m.reset()
    np.testing.assert_array_equal(m.state, z0)
    assert m.sample_index == 0
    with pytest.raises(ParameterError, match="state"):
        m.reset(state=np.zeros(3))
    with pytest.raises(ParameterError, match="n_samples"):
        m.advance(-1)
    with pytest.raises(ParameterError, match="sample_rate_hz"):
        GasJournalModel(base, sample_rate_hz=1234.5)
    dec = GasJournalModel(base, sample_rate_hz=base.sample_rate_hz / 4)
    c = dec.advance(50)
    assert c.displacement.shape == (4, 50) and c.stats["steps"] == 200
    assert c.keyphasor_s.size == 1
