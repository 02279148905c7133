"""Per-point evaluation: section, motion, lines and amplitudes against the linear limit.

With the linear bearing model (``bearing_model: linear``) and ``k3 = 0`` the rotor is a
linear 3-mass system; its steady unbalance response in x (the two journals move alike) is

    (2k1 − m_d ω² + iω c_d) X_d − 2k1 X_b = m_d e ω²
    −k1 X_d + (k1 + k_lin − m_b ω² + iω c_b) X_b = 0             (docs/model.md §2.2 eq. 6)

so x_d(t) = Re(X_d e^{iωt}): the keyphasor section (ωt = 2πn) is the single point Re(X_d)
(velocity −ω Im X_d), the record has RMS |X_d|/√2 and peak-to-peak 2|X_d|, and the
strongest line is order 1 with amplitude |X_d|. The slowest mode decays in ≈ 31 ms, so a
1 s transient leaves < 1e-10 of it; tolerances are set by the integrator (rtol 1e-8) and the
Hann peak interpolation (exact on a bin: the record holds whole turns).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rotorcm.apps.study import TIMING_COLUMNS, evaluate_point, parse_study, run_task

LINEAR = """\
model: ball_bearing
preset: jis6306
fixed:
  bearing_model: linear
  cubic_stiffness_n_per_m3: 0.0
  eccentricity_m: 2.0e-5
sweep:
  - parameter: shaft_speed_hz
    values: [30.0, 45.0]
simulation:
  transient_revolutions: 30
  continued_transient_revolutions: 45
  kept_revolutions: 32
  samples_per_revolution: 16
keep:
  poincare: [disc_x, disc_x_velocity]
  motion: true
  lines: {channel: disc_x, count: 3}
  amplitude: [disc_x]
execution: {points_per_task: 2}
output: out
"""


def _response(f_hz: float) -> complex:
    from rotor_sim_node.params import SimParams

    p = SimParams.from_preset("jis6306")
    r = p.rotor
    w = 2 * math.pi * f_hz
    k1, kl = r.shaft_stiffness_n_per_m, r.linear_bearing_stiffness_n_per_m
    a = np.array([[2 * k1 - r.disc_mass_kg * w**2 + 1j * w * r.disc_damping_n_s_per_m, -2 * k1],
                  [-k1, k1 + kl - r.journal_mass_kg * w**2 + 1j * w
                   * r.journal_damping_n_s_per_m]])
    rhs = np.array([r.disc_mass_kg * 2e-5 * w**2, 0.0])
    return complex(np.linalg.solve(a, rhs)[0])


def _numbers(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in TIMING_COLUMNS}


@pytest.fixture(scope="module")
def linear_rows(tmp_path_factory):
    spec = parse_study(LINEAR, base_dir=tmp_path_factory.mktemp("lin"))
    return spec, run_task(spec, 0)


@pytest.mark.parametrize("k", [0, 1])
def test_linear_unbalance_response(linear_rows, k):
    """Section, motion, amplitudes and the 1X line equal the frequency response."""
    spec, rows = linear_rows
    row = rows[k]
    f = spec.point_values(k)["shaft_speed_hz"]
    xd = _response(f)
    w = 2 * math.pi * f
    assert row["status"] == "ok" and row["section"] == "keyphasor"
    assert row["n_section"] == 32
    np.testing.assert_allclose(row["poincare_disc_x"], xd.real, rtol=1e-4, atol=1e-4 * abs(xd))
    np.testing.assert_allclose(row["poincare_disc_x_velocity"], -w * xd.imag, rtol=1e-4,
                               atol=1e-4 * w * abs(xd))
    assert row["motion"] == "period-1" and row["motion_period"] == 1
    assert row["disc_x_pp_m"] == pytest.approx(2 * abs(xd), rel=2e-3)  # 16 samples per turn
    assert row["disc_x_rms_m"] == pytest.approx(abs(xd) / math.sqrt(2), rel=1e-4)
    assert abs(row["disc_x_mean_m"]) < 1e-4 * abs(xd)
    assert row["lines_order"][0] == pytest.approx(1.0, abs=1e-6)
    assert row["lines_freq_hz"][0] == pytest.approx(f, rel=1e-6)
    assert row["lines_amplitude_m"][0] == pytest.approx(abs(xd), rel=1e-4)
    assert row["shaft_hz"] == f and row["cost_s"] > 0


def test_task_continues_from_the_previous_state(linear_rows):
    """Point 2 of a task starts from point 1's final state; without it, from equilibrium."""
    spec, rows = linear_rows
    first, carry = evaluate_point(spec, 0, None, task_id=0)
    assert _numbers(first) == _numbers(rows[0])
    cont, _ = evaluate_point(spec, 1, carry, task_id=0)
    assert _numbers(cont) == _numbers(rows[1])
    # a 1-revolution transient keeps the memory of the start: the two starts differ
    short = parse_study(LINEAR.replace("continued_transient_revolutions: 45",
                                       "continued_transient_revolutions: 1"))
    a, _ = evaluate_point(short, 1, carry)
    b, _ = evaluate_point(short, 1, None)
    assert a["poincare_disc_x"] != b["poincare_disc_x"]


def test_balanced_rotor_uses_the_cage_section():
    """No unbalance: the automatic section is the T_vc (cage pitch) section, docs/model.md §5."""
    spec = parse_study(LINEAR.replace("eccentricity_m: 2.0e-5", "eccentricity_m: 0.0")
                       .replace("values: [30.0, 45.0]", "values: [30.0]"))
    row, _ = evaluate_point(spec, 0)
    from rotor_sim_node.params import SimParams

    b = SimParams.from_preset("jis6306").bearing
    expected = spec.simulation.kept_revolutions * b.n_balls * b.cage_ratio
    assert row["section"] == "cage"
    assert abs(row["n_section"] - expected) <= 2


def test_diagnosis_per_point():
    """keep.diagnosis stores the analyzer's JSON with the point's shaft speed."""
    spec = parse_study(LINEAR.replace("amplitude: [disc_x]", "amplitude: [disc_x]\n  "
                                      "diagnosis: true").replace("values: [30.0, 45.0]",
                                                                 "values: [30.0]"))
    row, _ = evaluate_point(spec, 0)
    d = json.loads(row["diagnosis"])
    assert d["shaft_hz"] == pytest.approx(30.0, rel=1e-6)
    assert d["motion"] == row["motion"] == "period-1"
    assert row["diagnosis_fault"] == ("healthy" if not d["faults"] else d["faults"][0]["type"])


def test_failed_point_is_a_row_not_a_crash():
    """An invalid combination of two swept values fails that point only, with the reason."""
    spec = parse_study("""model: gas_journal
fixed: {n_theta: 24, n_eta: 4, steps_per_revolution: 40}
sweep:
  - parameter: circ_wave_amplitude_m
    values: [1.0e-6, 5.0e-6]
  - parameter: axial_wave_amplitude_m
    values: [1.0e-6, 5.0e-6]
simulation: {transient_revolutions: 2, kept_revolutions: 32, samples_per_revolution: 40}
keep: {poincare: [rotor_x]}
output: out
""")
    row, carry = evaluate_point(spec, 3, np.zeros(8))
    assert row["status"] == "failed" and carry is None
    assert "circ_wave_amplitude_m + axial_wave_amplitude_m" in row["message"]
    assert row["poincare_rotor_x"] == [] and row["shaft_hz"] is None and row["motion"] is None


def test_gas_journal_point():
    """The gas bearing model runs through the same evaluation (keyphasor section exact)."""
    spec = parse_study("""model: gas_journal
fixed: {n_theta: 24, n_eta: 4, steps_per_revolution: 40}
sweep:
  - parameter: half_rotor_mass_kg
    values: [0.1, 0.2]
simulation: {transient_revolutions: 10, kept_revolutions: 32, samples_per_revolution: 40}
keep: {poincare: [rotor_x, rotor_y], lines: true, amplitude: [rotor_x]}
output: out
""")
    rows = run_task(spec, 0)
    for row in rows:
        assert row["status"] == "ok", row["message"]
        assert row["n_section"] == 32 and len(row["poincare_rotor_y"]) == 32
        # the rotor stays inside the clearance circle (10 µm)
        assert max(abs(v) for v in row["poincare_rotor_x"]) < 10e-6
        assert row["lines_order"][0] == pytest.approx(1.0, abs=1e-3)  # unbalance 1X
