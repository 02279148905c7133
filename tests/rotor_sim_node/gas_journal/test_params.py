"""Parameters of the gas journal model: defaults, derived groups (docs/model.md §8 checks 23–25),
errors."""

from __future__ import annotations

import math

import pytest

from rotor_sim_node.gas_journal.params import (
    GasJournalParams,
    TimeScheme,
    UnbalanceConvention,
    bearing_number,
)
from rotorcm.errors import ParameterError


def test_bearing_number_spec_check_23():
    """Λ = 6μω/P_a (R/C_r)² = 10.5 for μ = 1.8e-5, ω = 6283, P_a = 1.013e5, R/C_r = 1250."""
    assert bearing_number(1.8e-5, 6283.0, 1.013e5, 12.5e-3, 10e-6) == pytest.approx(10.47, abs=0.01)
    p = GasJournalParams(speed_rad_s=6283.0)
    assert p.bearing_number == pytest.approx(10.47, abs=0.01)


def test_damping_from_ratio_spec_check_25():
    """c = 2ξ√(k m_b) = 20√m_b N s/m for k = 4e6, ξ = 0.005: 8.94 N s/m at m_b = 0.2 kg."""
    p = GasJournalParams()
    assert p.damping_n_s_per_m == pytest.approx(20 * math.sqrt(0.2), rel=1e-12)
    assert p.damping_n_s_per_m == pytest.approx(8.944, abs=1e-3)


def test_seed_and_assumed_defaults():
    """[S000] values and [A] defaults of docs/model.md §6.4 / §6.7."""
    p = GasJournalParams()
    assert (p.length_to_diameter, p.elastomer_stiffness_n_per_m, p.elastomer_damping_ratio,
            p.damping_exponent, p.unbalance_m) == (1.44, 4e6, 0.005, 1.0, 0.15e-6)
    assert (p.radius_m, p.clearance_m, p.sleeve_mass_kg) == (12.5e-3, 10e-6, 0.2)
    assert (p.n_theta, p.n_eta, p.steps_per_revolution) == (72, 16, 200)
    assert p.dtau == pytest.approx(2 * math.pi / 200)
    assert p.sor_tolerance == 1e-8
    assert p.axial_wavelength_effective_m == pytest.approx(0.5 * p.length_m)
    assert p.length_m == pytest.approx(0.036)


def test_nondimensional_groups():
    """Groups of docs/model.md §6.6 (11) from their definitions; load along +y by default."""
    p = GasJournalParams(half_rotor_mass_kg=0.5, speed_rad_s=2000.0)
    g = p.nondimensional()
    scale = 1.013e5 * 12.5e-3 * 0.036
    assert p.force_scale_n == pytest.approx(scale)
    assert g["M_s"] == pytest.approx(0.5 * 10e-6 * 2000.0**2 / scale)
    assert g["K"] == pytest.approx(4e6 * 10e-6 / scale)
    assert g["C"] == pytest.approx(p.damping_n_s_per_m * 10e-6 * 2000.0 / scale)
    assert g["rho"] == pytest.approx(0.015)
    assert g["F_ey"] == pytest.approx(0.5 * 9.80665 / scale)
    assert abs(g["F_ex"]) < 1e-15
    assert g["F_bx"] == g["F_by"] == 0.0
    assert p.with_updates(sleeve_gravity=True).nondimensional()["F_by"] > 0


def test_with_updates_coerces_strings_and_keeps_validation():
    """Flat ``--set`` style updates: strings become numbers / enums / bools."""
    p = GasJournalParams().with_updates(half_rotor_mass_kg="0.75", circ_wave_number="5",
                                        scheme="rk4", sleeve_gravity="true",
                                        unbalance_convention="seed_literal")
    assert p.half_rotor_mass_kg == 0.75 and p.circ_wave_number == 5
    assert p.scheme is TimeScheme.RK4 and p.sleeve_gravity is True
    assert p.unbalance_convention is UnbalanceConvention.SEED_LITERAL
    with pytest.raises(ParameterError, match="one of"):
        p.with_updates(no_such_key=1)
    with pytest.raises(ParameterError, match="scheme"):
        p.with_updates(scheme="euler")


@pytest.mark.parametrize(("key", "value", "match"), [
    ("radius_m", 0.0, "radius_m"),
    ("clearance_m", 1e-3, "clearance_m"),
    ("half_rotor_mass_kg", -1.0, "half_rotor_mass_kg"),
    ("speed_rad_s", float("nan"), "speed_rad_s"),
    ("circ_wave_number", 2.5, "circ_wave_number"),
    ("circ_wave_amplitude_m", 10e-6, "circ_wave_amplitude_m"),
    ("sor_factor", 2.0, "sor_factor"),
    ("n_eta", 1, "n_eta"),
    ("steps_per_revolution", 4, "steps_per_revolution"),
    ("sleeve_gravity", 1, "sleeve_gravity"),
])
def test_invalid_values_name_parameter_and_range(key, value, match):
    """Every bad value raises ParameterError naming the parameter."""
    with pytest.raises(ParameterError, match=match):
        GasJournalParams(**{key: value})


def test_waviness_must_leave_a_film_and_be_resolved():
    """A + A_a < 0.9 C_r (docs/model.md §6.2) and ≥ 8 grid points per circumferential wave."""
    with pytest.raises(ParameterError, match=r"0\.9"):
        GasJournalParams(circ_wave_amplitude_m=5e-6, axial_wave_amplitude_m=4.5e-6)
    with pytest.raises(ParameterError, match="n_theta"):
        GasJournalParams(circ_wave_number=10, n_theta=72)


def test_flat_json_round_trip_and_specs():
    """to_json / from_flat_dict round trip; param_specs names every field with its unit."""
    import json

    from rotor_sim_node.gas_journal.params import param_specs

    p = GasJournalParams(circ_wave_number=5, circ_wave_amplitude_m=1e-6, scheme=TimeScheme.RK4)
    data = json.loads(p.to_json())
    assert data["model"] == "gas_journal" and data["scheme"] == "rk4"
    assert GasJournalParams.from_flat_dict(data) == p
    specs = {s.name: s for s in param_specs(p)}
    assert set(specs) == set(data) - {"model"}
    assert specs["half_rotor_mass_kg"].unit == "kg"
    assert specs["scheme"].choices == ("seed_taylor", "verlet", "rk4")
    assert "Half rotor mass" in specs["half_rotor_mass_kg"].description
