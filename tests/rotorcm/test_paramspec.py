"""ParamSpec checks (no ROS): coercion, ranges with open bounds, choices, protected sets."""

from __future__ import annotations

import math

import pytest

from rotorcm.errors import ParameterError
from rotorcm.paramspec import (
    PROTECTED_REASON,
    ParamSpec,
    Range,
    check_changes,
    check_value,
    closest_names,
    describe_change,
    renamed,
)

SPEED = ParamSpec("shaft_speed_hz", 16.0, "shaft speed", "Hz", 0.0, 500.0, lo_open=True)
COUNT = ParamSpec("chunk_samples", 200, "samples", "", 10, 1000)
DIRECTION = ParamSpec("excitation_direction", "x", "direction", choices=("x", "y"))
FLAG = ParamSpec("publish_clock", False, "clock")
WARN = ParamSpec("warn_confidence", 0.3, "warn", "", 0.0, 1.0, protected=True)


def test_int_for_double_is_coerced_and_integral_float_for_int():
    """-p shaft_speed_hz:=30 (an int, as launch YAML writes it) becomes 30.0."""
    v = check_value(SPEED, 30)
    assert v == 30.0 and isinstance(v, float)
    n = check_value(COUNT, 400.0)
    assert n == 400 and isinstance(n, int)


@pytest.mark.parametrize(("spec", "value", "allowed"), [
    (SPEED, 0.0, "(0, 500]"),          # open lower bound
    (SPEED, 1e6, "(0, 500]"),
    (SPEED, math.nan, "(0, 500]"),
    (SPEED, "fast", "(0, 500]"),
    (SPEED, True, "(0, 500]"),         # a bool is not a number here
    (COUNT, 5, "integer in [10, 1000]"),
    (COUNT, 12.5, "integer in [10, 1000]"),
    (DIRECTION, "z", "x | y"),
    (FLAG, 1, "true | false"),
])
def test_bad_values_name_parameter_value_and_range(spec, value, allowed):
    with pytest.raises(ParameterError) as info:
        check_value(spec, value)
    err = info.value
    assert err.name == spec.name and err.allowed == allowed
    assert f"{spec.name}=" in str(err) and allowed in str(err)


def test_range_checks_and_text():
    rng = Range(0.0, 1e-3, hi_open=True)
    assert rng.check("gap", 5e-4) == 5e-4 and rng.text == "[0, 0.001)"
    with pytest.raises(ParameterError, match=r"gap=0.001.*\[0, 0.001\)"):
        rng.check("gap", 1e-3)
    assert Range(3, 100, integer=True).text == "integer in [3, 100]"
    spec = ParamSpec.ranged("gap", 2e-5, "gap", "m", rng)
    assert (spec.lo, spec.hi, spec.lo_open, spec.hi_open) == (0.0, 1e-3, False, True)


def test_check_changes_protected_and_unknown():
    specs = {s.name: s for s in (SPEED, WARN)}
    with pytest.raises(ParameterError) as info:
        check_changes(specs, {"warn_confidence": 1.0}, allow_protected=False)
    assert "allow_runtime_reconfigure:=true" in str(info.value)
    assert info.value.allowed == PROTECTED_REASON
    out = check_changes(specs, {"warn_confidence": 1, "use_sim_time": True},
                        allow_protected=True)
    assert out == {"warn_confidence": 1.0}  # coerced, rclpy's own parameter left out


def test_renamed_and_helpers():
    err = renamed(ParameterError("direction", "z", "x | y"), {"direction": "excitation_direction"})
    assert err.name == "excitation_direction" and "excitation_direction='z'" in str(err)
    assert "direction=" not in str(err).replace("excitation_direction", "")
    assert describe_change("window_s", 4.0, 6.0) == "parameter window_s: 4.0 -> 6.0"
    names = ["shaft_speed_rpm", "window_s", "hop_s", "machine_id"]
    assert closest_names("speed_rpm", names)[0] == "shaft_speed_rpm"
    assert closest_names("windw_s", names)[0] == "window_s"
    assert closest_names("qqq", names) == []
