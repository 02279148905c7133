"""BallBearingRotor: linear-limit analytic response, energy, static numbers, streaming API.

Analytic references: the linear 3-mass system ``M q̈ + C q̇ + K q = F e^{iωt}`` (docs/model.md eq. 6
with the bearing replaced by a linear spring, k3 = 0) solved in closed form; docs/model.md §2.4 / §8
checks 10–12 (static sag, disc mode).
"""

from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import (
    CHANNEL_NAMES,
    BallBearingRotor,
    simulate,
    static_equilibrium,
)
from rotor_sim_node.chunk import SimulationError, chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity

sys.path.insert(0, str(Path(__file__).parent))
import naive

LINEAR = dict(bearing_model="linear", cubic_stiffness_n_per_m3=0.0, rtol=1e-10, atol_m=1e-14,
              atol_m_per_s=1e-11)


def _first_critical_hz(prm):
    m, _, kk = naive.linear_matrices(prm)
    w2 = np.linalg.eigvals(np.linalg.solve(m, kk)).real
    return math.sqrt(w2.min()) / (2 * math.pi)


def _analytic(prm):
    """Complex amplitudes X of q = Re(X e^{iωt}) for the unbalance force."""
    m, c, kk = naive.linear_matrices(prm)
    w = 2 * math.pi * prm.speed.shaft_speed_hz
    f = np.zeros(6, complex)
    f[0] = prm.rotor.disc_mass_kg * prm.unbalance.eccentricity_m * w * w
    f[1] = -1j * f[0]
    return np.linalg.solve(kk - w * w * m + 1j * w * c, f), w


@pytest.mark.parametrize("ratio", [0.3, 0.9, 1.0, 1.02, 1.6])
def test_linear_unbalance_response_matches_analytic(ratio):
    """Disc amplitude and phase vs the analytic 3-mass solution within 1e-4 (near critical)."""
    base = SimParams.from_preset("jis6306", **LINEAR)
    fs = ratio * _first_critical_hz(base)
    prm = base.with_updates(shaft_speed_hz=fs, eccentricity_m=5e-5, unbalance_phase_rad=0.4)
    x, w = _analytic(prm)
    x = x * np.exp(1j * 0.4)
    q0 = static_equilibrium(prm)
    rotor = BallBearingRotor(prm, sample_rate_hz=64 * fs)
    rotor.reset(state=np.r_[q0 + x.real, (1j * w * x).real])
    rotor.advance(64 * 20)           # 20 revolutions
    chunk = rotor.advance(64 * 10)          # fit 10 revolutions
    t = chunk.times_s
    basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    for ch in (0, 1):
        coef = np.linalg.lstsq(basis, chunk.displacement[ch], rcond=None)[0]
        sim = coef[0] - 1j * coef[1]
        assert abs(sim - x[ch]) < 1e-4 * abs(x[ch]), (CHANNEL_NAMES[ch], sim, x[ch])


def test_energy_conserved_undamped_unforced():
    """No damping, forcing or gravity: kinetic + shaft (incl. cubic) + spring energy is constant
    over 1000 periods of the lowest mode, to the tolerance."""
    prm = SimParams.from_preset(
        "jis6306", bearing_model="linear", cubic_stiffness_n_per_m3=1e16,
        disc_damping_n_s_per_m=0.0, journal_damping_n_s_per_m=0.0, gravity_m_per_s2=0.0,
        eccentricity_m=0.0, rtol=1e-11, atol_m=1e-16, atol_m_per_s=1e-13)
    r = prm.rotor
    masses = np.array([r.disc_mass_kg] * 2 + [r.journal_mass_kg] * 4)

    def energy(q, v):
        e = 0.5 * np.sum(masses[:, None] * v**2, axis=0)
        for j in (2, 4):
            rho2 = (q[0] - q[j]) ** 2 + (q[1] - q[j + 1]) ** 2
            e += 0.5 * r.shaft_stiffness_n_per_m * rho2
            e += 0.25 * r.cubic_stiffness_n_per_m3 * rho2**2
            e += 0.5 * r.linear_bearing_stiffness_n_per_m * (q[j] ** 2 + q[j + 1] ** 2)
        return e

    f1 = _first_critical_hz(prm)
    rotor = BallBearingRotor(prm, sample_rate_hz=8 * f1)
    rotor.reset(state=[20e-6, -10e-6, 2e-6, 1e-6, -3e-6, 0, 0, 0.01, 0, -0.02, 0.01, 0])
    chunk = rotor.advance(8 * 1000)
    e = energy(chunk.displacement, chunk.velocity)
    assert np.max(np.abs(e / e[0] - 1.0)) < 1e-7


@pytest.mark.parametrize(("gap_um", "bottom", "straddle"),
                         [(0.0, 4.00, 4.03), (10.0, 15.60, 15.15), (20.0, 26.01, 25.97)])
def test_static_journal_sag_check10(gap_um, bottom, straddle):
    """docs/model.md §8 check 10: journal sag under W = 196.7 N, ball at bottom / two balls
    straddling."""
    for cage, want in ((-math.pi / 2, bottom), (-math.pi / 2 + math.pi / 8, straddle)):
        prm = SimParams.from_preset("jis6306", radial_gap_m=gap_um * 1e-6,
                                    cage_initial_angle_rad=cage)
        q = static_equilibrium(prm)
        assert -q[3] * 1e6 == pytest.approx(want, abs=0.006)
        assert q[3] == pytest.approx(q[5], abs=1e-15) and abs(q[2]) < 1e-12


def test_static_equilibrium_with_bottom_ball_in_a_deep_inner_spall():
    """The bottom ball sits in an inner-race spall deeper than Newton's start offset (5 µm), so
    at the start no ball touches and the Jacobian is singular in y (the plain iteration
    wandered, 'did not converge, residual 183 N'). The fallback's fictitious spring lets
    gravity pull the journals into contact on the neighbouring balls; the result balances the
    weight and lies below the clearance circle of those balls (y < −gap / cos(pitch))."""
    n_balls = 7
    pitch = 2 * math.pi / n_balls
    gap = 2.240118700115133e-05        # a failing draw of the diagnosis benchmark, to the digit:
    prm = SimParams.from_preset(
        "jis6306", n_balls=n_balls, inner_race_contact_diameter_m=0.03418,
        outer_race_contact_diameter_m=0.05482, hertz_constant_n_per_m1_5=1.2e10,
        radial_gap_m=gap, cage_initial_angle_rad=(1.5 * math.pi) % pitch,
        inner_spall_depth_m=7.25915309504479e-06, inner_spall_width_rad=0.0771741249585521,
        inner_spall_angle_rad=-1.571934008470955)   # whether Newton wanders depends on them
    q = static_equilibrium(prm)
    assert q[3] < -gap / math.cos(pitch)
    forces = _static_forces_n(prm, q)
    assert np.max(np.abs(forces)) < 1e-6


def _static_forces_n(prm, q):
    """Residual of the static force balance at q (N), unbalance removed."""
    from rotor_sim_node import ball_rotor

    p = ball_rotor.pack_params(prm, cage_angle_rad=prm.rotor.cage_initial_angle_rad)
    p[ball_rotor.K.P_UNB] = 0.0
    nd = q.size
    masses = np.where(np.arange(nd) < 2, prm.rotor.disc_mass_kg, prm.rotor.journal_mass_kg)
    return ball_rotor._static_forces(q, p) * masses


def test_disc_sag_check11():
    """docs/model.md §8 check 11: disc sag relative to the journals m_d g/(2 k1) = 6.30 μm (k3 =
    0)."""
    prm = SimParams.from_preset("jis6306", cubic_stiffness_n_per_m3=0.0)
    q = static_equilibrium(prm)
    assert (q[3] - q[1]) * 1e6 == pytest.approx(6.30, abs=0.005)
    assert (q[3] - q[1]) == pytest.approx(32.1 * 9.81 / 5e7, rel=1e-9)


def test_disc_mode_with_journals_held_check12():
    """docs/model.md §8 check 12: free disc vibration with (nearly) rigid bearings at 198.6 Hz."""
    prm = SimParams.from_preset("jis6306", bearing_model="linear",
                                linear_bearing_stiffness_n_per_m=1e12, cubic_stiffness_n_per_m3=0.0,
                                disc_damping_n_s_per_m=0.0, journal_damping_n_s_per_m=0.0,
                                gravity_m_per_s2=0.0, eccentricity_m=0.0, rtol=1e-9)
    rotor = BallBearingRotor(prm, sample_rate_hz=20000.0)
    rotor.reset(state=[1e-5] + [0.0] * 11)
    x = rotor.advance(2000).displacement[0]
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    frac = up + (-x[up]) / (x[up + 1] - x[up])       # interpolated zero crossings
    f = (len(frac) - 1) / ((frac[-1] - frac[0]) / 20000.0)
    assert f == pytest.approx(198.6, abs=0.1)
    assert 2 * math.pi * f == pytest.approx(math.sqrt(5e7 / 32.1), rel=1e-4)


# ---- streaming API --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def faulty():
    return SimParams.from_preset("jis6306", outer_waviness_pmax_m=1e-6, shaft_speed_hz=25.0)


def test_chunked_equals_one_shot(faulty):
    """advance(a) + advance(b) continues seamlessly: same samples as advance(a + b)."""
    one = BallBearingRotor(faulty, sample_rate_hz=3200.0).advance(1600)
    rotor = BallBearingRotor(faulty, sample_rate_hz=3200.0)
    parts = [rotor.advance(n) for n in (1, 399, 700, 500)]
    assert [c.first_sample_index for c in parts] == [0, 1, 400, 1100]
    disp = np.hstack([c.displacement for c in parts])
    scale = np.ptp(one.displacement, axis=1).max()
    # different step sequences at the chunk ends: equal to the integration tolerance
    assert np.max(np.abs(disp - one.displacement)) < 1e-5 * scale
    kp = np.concatenate([c.keyphasor_s for c in parts])
    np.testing.assert_allclose(kp, one.keyphasor_s, atol=1e-12)
    assert parts[-1].first_revolution_index + parts[-1].keyphasor_s.size == one.keyphasor_s.size


def test_keyphasor_states_are_interpolated_exactly(faulty):
    """With fs = 128 f_s the keyphasor instants fall on samples: dense-output states agree."""
    rotor = BallBearingRotor(faulty, sample_rate_hz=128 * 25.0)
    c = rotor.advance(128 * 10)
    np.testing.assert_allclose(c.keyphasor_s, np.arange(10) / 25.0, atol=1e-12)
    idx = np.round(c.keyphasor_s * c.sample_rate_hz).astype(int)
    scale = np.ptp(c.displacement, axis=1).max()
    assert np.max(np.abs(c.keyphasor_states[:, :6] - c.displacement[:, idx].T)) < 1e-9 * scale
    assert np.allclose(c.shaft_angle_rad[idx], 0.0, atol=1e-9)


def test_speed_change_keeps_angles_and_state_continuous(faulty):
    """Changing speed between calls: shaft angle and state continue; keyphasor period changes."""
    rotor = BallBearingRotor(faulty, sample_rate_hz=4000.0)
    a = rotor.advance(1000)
    angle, state = rotor.shaft_angle_rad, rotor.state
    rotor.update(shaft_speed_hz=40.0, outer_waviness_pmax_m=2e-6)
    b = rotor.advance(1000)
    dt = 1 / 4000.0
    assert b.shaft_angle_rad[0] == pytest.approx(angle, abs=1e-12)
    assert a.shaft_angle_rad[-1] + 2 * math.pi * 25.0 * dt == pytest.approx(
        angle + 2 * math.pi * (a.shaft_angle_rad[-1] > angle), abs=1e-9)
    np.testing.assert_allclose(b.displacement[:, 0], state[:6])
    assert np.diff(b.keyphasor_s) == pytest.approx(np.full(b.keyphasor_s.size - 1, 1 / 40.0))
    assert b.first_revolution_index == a.first_revolution_index + a.keyphasor_s.size
    assert b.shaft_speed_hz == 40.0 and rotor.params.faults.outer_waviness_pmax_m == 2e-6


def test_set_state_continues_at_the_current_time_and_angles(faulty):
    """set_state keeps the sample index, angles and section phases (unlike reset): the same
    state continues the same trajectory, a perturbed state a nearby one in lockstep."""
    rotor = BallBearingRotor(faulty, sample_rate_hz=4000.0)
    rotor.advance(1000)
    twin = copy.deepcopy(rotor)
    angle, index, state = rotor.shaft_angle_rad, rotor.sample_index, rotor.state
    twin.set_state(state)
    assert (twin.shaft_angle_rad, twin.sample_index) == (angle, index)
    a, b = rotor.advance(800), twin.advance(800)
    np.testing.assert_allclose(b.displacement[:, 0], state[:6])
    scale = np.ptp(a.displacement, axis=1).max()
    assert np.max(np.abs(a.displacement - b.displacement)) < 1e-5 * scale
    np.testing.assert_allclose(b.keyphasor_s, a.keyphasor_s, atol=1e-12)
    np.testing.assert_allclose(b.vc_s, a.vc_s, atol=1e-12)
    kicked = rotor.state
    kicked[6] += 1e-4  # disc x velocity (m/s)
    twin.set_state(kicked)
    assert twin.state[6] == pytest.approx(rotor.state[6] + 1e-4)
    assert twin.advance(10).first_sample_index == rotor.sample_index
    for bad in (np.zeros(5), np.full(12, np.nan)):
        with pytest.raises(ParameterError, match="state"):
            twin.set_state(bad)


def test_symmetric_model_matches_full_model(faulty):
    """The 4-DOF reduction gives the 6-DOF result for identical bearings; switching maps states."""
    full = simulate(faulty, 0.2, 2000.0)
    sym = simulate(faulty.with_updates(symmetric=True), 0.2, 2000.0)
    scale = np.ptp(full.displacement, axis=1).max()
    assert np.max(np.abs(full.displacement - sym.displacement)) < 1e-5 * scale
    rotor = BallBearingRotor(faulty, sample_rate_hz=2000.0)
    rotor.advance(100)
    rotor.update(symmetric=True)
    assert rotor.state.size == 8
    rotor.update(symmetric=False)
    assert rotor.state.size == 12


def test_outputs_acceleration_forces_and_records(faulty):
    """Acceleration (RHS), bearing forces and conversion to the shared records."""
    rotor = BallBearingRotor(faulty, sample_rate_hz=20000.0, with_acceleration=True,
                             with_forces=True)
    rotor.advance(2000)
    c = rotor.advance(4000)
    v = c.velocity[1]
    num = np.gradient(v, 1 / 20000.0)
    assert np.max(np.abs(num[5:-5] - c.acceleration[1][5:-5])) < 0.05 * np.ptp(c.acceleration[1])
    # static balance on average: bearings carry the weight (docs/model.md §2.4: 196.7 N each)
    assert np.mean(c.bearing_force[1]) == pytest.approx(196.7, rel=0.01)
    disp, vel, shaft = chunk_to_records(c, start_ns=10**9)
    assert disp.quantity is Quantity.DISPLACEMENT and vel.unit == "m/s"
    assert disp.channel_names == CHANNEL_NAMES and disp.first_sample_index == 2000
    assert disp.stamp_ns == 10**9 + 100_000_000
    assert shaft.first_revolution_index == c.first_revolution_index
    assert shaft.interval_s == pytest.approx(0.2)
    np.testing.assert_array_equal(disp.samples, c.displacement)


def test_sensor_noise_is_seeded_and_chunk_invariant(faulty):
    """Noise level as configured, reproducible by seed, independent of the chunking."""
    noisy = faulty.with_updates(noise_displacement_m=1e-7, noise_seed=3)
    a = BallBearingRotor(noisy, sample_rate_hz=2000.0).advance(1000)
    clean = BallBearingRotor(faulty, sample_rate_hz=2000.0).advance(1000)
    n_a = a.displacement - clean.displacement
    assert np.std(n_a) == pytest.approx(1e-7, rel=0.05)
    r, rc = (BallBearingRotor(x, sample_rate_hz=2000.0) for x in (noisy, faulty))
    n_b = np.hstack([r.advance(n).displacement - rc.advance(n).displacement for n in (300, 700)])
    np.testing.assert_allclose(n_b, n_a, atol=1e-15)
    other = BallBearingRotor(noisy.with_updates(noise_seed=4), sample_rate_hz=2000.0)
    assert np.std(other.advance(1000).displacement - clean.displacement - n_a) > 1e-7


def test_reset_and_invalid_calls(faulty):
    rotor = BallBearingRotor(faulty, sample_rate_hz=1000.0)
    first = rotor.advance(50)
    rotor.reset()
    again = rotor.advance(50)
    np.testing.assert_array_equal(first.displacement, again.displacement)
    assert rotor.advance(0).n_samples == 0
    for bad in (-1, 1.5, "10"):
        with pytest.raises(ParameterError, match="n_samples"):
            rotor.advance(bad)
    with pytest.raises(ParameterError, match="state"):
        rotor.reset(state=np.zeros(5))
    with pytest.raises(ParameterError, match="sample_rate_hz"):
        BallBearingRotor(faulty, sample_rate_hz=0.0)
    with pytest.raises(ParameterError, match="params"):
        BallBearingRotor({"shaft_speed_hz": 1.0}, sample_rate_hz=1.0)
    with pytest.raises(ParameterError, match="duration_s"):
        simulate(faulty, -1.0, 1000.0)


def test_diverging_state_raises_simulation_error(faulty):
    """A state the integrator cannot follow raises SimulationError and leaves the model intact."""
    rotor = BallBearingRotor(faulty, sample_rate_hz=1000.0)
    rotor._z[:] = np.nan  # what a blown-up state looks like to the kernel
    with pytest.raises(SimulationError, match="integration failed"):
        rotor.advance(10)
    assert rotor.sample_index == 0
