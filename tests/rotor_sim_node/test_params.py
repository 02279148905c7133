"""Parameter dataclasses of the ball-bearing rotor: defaults, flat keys, every invalid path."""

from __future__ import annotations

import dataclasses
import enum
import json
import math

import pytest

from rotor_sim_node.params import (
    BearingSide,
    FaultParams,
    IntegratorParams,
    RotorParams,
    SensorParams,
    ShaftLaw,
    SimParams,
    SpeedParams,
    UnbalanceParams,
    describe_params,
    param_keys,
)
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import ParameterError, PresetError

GROUPS = [RotorParams, UnbalanceParams, SpeedParams, FaultParams, SensorParams,
          IntegratorParams]


def _bad_values(f: dataclasses.Field) -> list[object]:
    """Values outside the documented range of one field."""
    md, default = f.metadata, f.default
    if isinstance(default, bool):
        return ["perhaps", 2]
    if isinstance(default, enum.Enum):
        return ["no_such_choice"]
    if isinstance(default, int):
        return [md["lo"] - 1, md["hi"] + 1, 1.5]
    out: list[object] = [math.nan, math.inf, "abc"]
    if md["lo"] is not None and math.isfinite(md["lo"]):
        out.append(md["lo"] if md["lo_open"] else md["lo"] - abs(md["lo"]) * 0.5 - 1e-9)
    if md["hi"] is not None and math.isfinite(md["hi"]):
        out.append(md["hi"] if md["hi_open"] else md["hi"] * 1.5 + 1e-9)
    return out


CASES = [(f.name, bad) for cls in GROUPS for f in dataclasses.fields(cls)
         for bad in _bad_values(f)]


def test_defaults_are_spec_values():
    """[A]/[C] defaults of docs/model.md §3 (Table 3.1/3.2, §5 tolerances)."""
    p = SimParams.from_preset("jis6306")
    r = p.rotor
    assert (r.disc_mass_kg, r.journal_mass_kg, r.shaft_stiffness_n_per_m) == (32.1, 4.0, 2.5e7)
    assert (r.disc_damping_n_s_per_m, r.journal_damping_n_s_per_m) == (2100.0, 1050.0)
    assert r.cubic_stiffness_n_per_m3 == 1e16 and r.shaft_law is ShaftLaw.ISOTROPIC
    assert p.bearing.radial_gap_m == 20e-6 and p.bearing.hertz_constant_n_per_m1_5 == 13.34e9
    assert p.unbalance.eccentricity_m == 5e-5
    assert p.faults.inner_waviness_rotates and p.faults.ball_waviness_two_point
    assert not p.faults.ball_waviness_all_balls
    assert (p.integrator.rtol, p.integrator.atol_m) == (1e-8, 1e-12)


@pytest.mark.parametrize(("key", "bad"), CASES, ids=[f"{k}={v!r}" for k, v in CASES])
def test_invalid_value_names_parameter_value_and_range(key, bad):
    """Every field rejects out-of-range / wrongly typed values with ParameterError(name, ...)."""
    with pytest.raises(ParameterError) as info:
        SimParams.from_preset("jis6306", **{key: bad})
    assert info.value.name == key
    assert str(bad) in str(info.value) or repr(bad) in str(info.value)
    assert "allowed" in str(info.value)


@pytest.mark.parametrize(("key", "bad"), [("radial_gap_m", -1e-6), ("n_balls", 2),
                                          ("hertz_constant_n_per_m1_5", 0.0),
                                          ("outer_race_contact_diameter_m", 0.01)])
def test_invalid_bearing_values(key, bad):
    """Bearing keys are validated by BearingGeometry (negative clearance, Nb < 3, ...)."""
    with pytest.raises(ParameterError, match=key):
        SimParams.from_preset("jis6306").set_param(key, bad)


def test_unknown_key_lists_valid_keys():
    """An unknown flat key names itself and lists the valid keys."""
    with pytest.raises(ParameterError) as info:
        SimParams.from_preset("jis6306", clearance=1e-5)
    assert "clearance" in str(info.value) and "radial_gap_m" in str(info.value)
    with pytest.raises(ParameterError):
        SimParams().get_param("nope")


def test_unknown_preset_lists_presets():
    with pytest.raises(PresetError, match=r"jis6306.*skf6205|skf6205.*jis6306"):
        SimParams.from_preset("nosuch")


def test_symmetric_model_rejects_one_sided_faults():
    with pytest.raises(ParameterError, match="faulty_bearing"):
        SimParams.from_preset("jis6306", symmetric=True, faulty_bearing="left")


def test_string_values_are_coerced_like_cli_input():
    """``--set`` passes strings; they become typed values."""
    p = SimParams.from_preset("jis6306").with_updates(
        shaft_speed_hz="25", outer_waviness_order="9", inner_waviness_rotates="false",
        shaft_law="component_wise", faulty_bearing="right")
    assert p.speed.shaft_speed_hz == 25.0 and p.faults.outer_waviness_order == 9
    assert p.faults.inner_waviness_rotates is False
    assert p.rotor.shaft_law is ShaftLaw.COMPONENT_WISE
    assert p.faults.faulty_bearing is BearingSide.RIGHT
    with pytest.raises(ParameterError, match="inner_waviness_rotates"):
        p.set_param("inner_waviness_rotates", "perhaps")


def test_flat_dict_json_round_trip():
    """as_flat_dict → JSON → from_flat_dict gives the same parameters (bag metadata path)."""
    p = SimParams.from_preset("skf6205", inner_waviness_pmax_m=1e-6, symmetric=True,
                              shaft_speed_hz=29.95)
    q = SimParams.from_flat_dict(json.loads(p.to_json()))
    assert q == p
    assert set(p.as_flat_dict()) == set(param_keys()) | {"preset", "bearing_name"}


def test_describe_params_covers_every_key_with_unit_and_range():
    infos = describe_params()
    assert sorted(i.key for i in infos) == param_keys()
    assert all(i.unit and i.allowed for i in infos)
    speed = next(i for i in infos if i.key == "shaft_speed_hz")
    assert speed.unit == "Hz" and speed.allowed == "[0, 500]"


@pytest.mark.parametrize("key", ["radial_gap_m", "hertz_constant_n_per_m1_5"])
def test_bearing_range_text_matches_bearing_geometry(key):
    """The documented range of bearing keys matches BearingGeometry's own check."""
    info = next(i for i in describe_params() if i.key == key)
    hi = float(info.allowed.strip("[]()").split(",")[1])
    base = SimParams.from_preset("jis6306").bearing
    dataclasses.replace(base, **{key: hi})  # the upper bound is accepted
    with pytest.raises(ParameterError):
        dataclasses.replace(base, **{key: hi * 1.01})
    assert isinstance(base, BearingGeometry)
