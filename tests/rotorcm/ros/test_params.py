"""Parameter descriptors carry unit and range; rclpy enforces the range; start-up overrides
are checked (coerced or refused), unknown ones warned; run-time sets guarded and logged."""

from __future__ import annotations

import sys

import pytest
from rclpy.parameter import Parameter

from rotorcm.errors import ParameterError
from rotorcm.paramspec import ParamSpec
from rotorcm.ros.main import default_discovery_range
from rotorcm.ros.params import RuntimeParams, declare_all, descriptor, warn_undeclared


def test_descriptors_and_range_enforced(ros_graph):
    """Declared descriptors read back; out-of-range set fails naming the parameter range."""
    node = ros_graph.node("param_node")
    values = declare_all(node, [
        ParamSpec("shaft_speed_hz", 16.0, "shaft speed", "Hz", 0.0, 500.0),
        ParamSpec("chunk_samples", 200, "samples per chunk", "", 1, 100000),
        ParamSpec("machine_id", "m1", "machine id", read_only=True),
        ParamSpec("publish_clock", False, "publish /clock"),
    ])
    assert values == {"shaft_speed_hz": 16.0, "chunk_samples": 200, "machine_id": "m1",
                      "publish_clock": False}
    desc = node.describe_parameter("shaft_speed_hz")
    assert desc.description == "shaft speed (Hz)"
    assert desc.floating_point_range[0].to_value == 500.0
    assert node.describe_parameter("chunk_samples").integer_range[0].from_value == 1
    res = node.set_parameters([Parameter("shaft_speed_hz", value=600.0)])[0]
    assert not res.successful and "out of range" in res.reason
    res = node.set_parameters([Parameter("machine_id", value="m2")])[0]
    assert not res.successful
    assert node.get_parameter("shaft_speed_hz").value == 16.0


def _override_node(ros_graph, name, **overrides):
    return ros_graph.node(name, parameter_overrides=[Parameter(k, value=v)
                                                     for k, v in overrides.items()])


def test_int_override_for_double_is_coerced(ros_graph):
    """-p shaft_speed_hz:=30 (int, as launch YAML writes it) is declared as 30.0."""
    node = _override_node(ros_graph, "coerce_node", shaft_speed_hz=30, chunk_samples=400.0)
    values = declare_all(node, [
        ParamSpec("shaft_speed_hz", 16.0, "shaft speed", "Hz", 0.0, 500.0),
        ParamSpec("chunk_samples", 200, "samples per chunk", "", 1, 100000)])
    assert values == {"shaft_speed_hz": 30.0, "chunk_samples": 400}
    assert isinstance(node.get_parameter("shaft_speed_hz").value, float)


def test_bad_override_raises_parameter_error_naming_range(ros_graph):
    """An out-of-range or wrongly typed override is a ParameterError (ERROR line, exit 1)."""
    node = _override_node(ros_graph, "bad_node", window_s=1e6, label=3)
    with pytest.raises(ParameterError, match=r"window_s=1000000.0.*\[0.05, 600\]"):
        declare_all(node, [ParamSpec("window_s", 4.0, "window", "s", 0.05, 600.0)])
    with pytest.raises(ParameterError, match="label=3"):
        declare_all(node, [ParamSpec("label", "a", "label")])


def test_every_numeric_descriptor_has_a_range():
    """Unbounded sides get the type's limits; open bounds are stated in the constraints."""
    d = descriptor(ParamSpec("x", 1.0, "x", "m", 0.0, None, lo_open=True))
    assert d.floating_point_range[0].from_value == 0.0
    assert d.floating_point_range[0].to_value == sys.float_info.max
    assert d.additional_constraints == "allowed (0, inf)"
    n = descriptor(ParamSpec("n", 3, "n"))
    assert n.integer_range[0].from_value == -(2**63) and n.integer_range[0].to_value == 2**63 - 1


def test_undeclared_override_warned_with_closest_names(ros_graph):
    """speed_rpm (the old launch example) is reported with the declared neighbours."""
    node = _override_node(ros_graph, "typo_node", speed_rpm=1500.0, window_s=6.0)
    declare_all(node, [ParamSpec("shaft_speed_rpm", 0.0, "speed", "rpm", 0.0, 6e5),
                       ParamSpec("window_s", 4.0, "window", "s", 0.05, 600.0)])
    unknown = warn_undeclared(node)
    assert list(unknown) == ["speed_rpm"] and unknown["speed_rpm"][0] == "shaft_speed_rpm"


def test_runtime_params_protected_and_change_log(ros_graph):
    """A protected parameter needs allow_runtime_reconfigure; accepted changes log old -> new."""
    node = ros_graph.node("guard_node")
    specs = [ParamSpec("warn_confidence", 0.3, "warn", "", 0.0, 1.0, protected=True),
             ParamSpec("window_s", 4.0, "window", "s", 0.05, 600.0)]
    declare_all(node, specs)
    locked = RuntimeParams(node, specs)
    with pytest.raises(ParameterError, match="allow_runtime_reconfigure:=true"):
        locked.check([Parameter("warn_confidence", value=1.0)])
    assert locked.check([Parameter("window_s", value=6.0)]) == {"window_s": 6.0}
    unlocked = RuntimeParams(node, specs, allow_protected=True)
    assert unlocked.check([Parameter("warn_confidence", value=0.5)]) == {"warn_confidence": 0.5}
    lines = locked.log_accepted({"window_s": 4.0, "warn_confidence": 0.3},
                                {"window_s": 6.0, "warn_confidence": 0.3})
    assert lines == ["parameter window_s: 4.0 -> 6.0"]  # an unchanged value is not logged


def test_default_discovery_range():
    """Unset (or empty) -> LOCALHOST with a note; a user's choice is kept, no note."""
    env: dict[str, str] = {}
    note = default_discovery_range(env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST" and "LOCALHOST" in note
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    assert default_discovery_range(env) is None and env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": ""}
    assert default_discovery_range(env) and env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
