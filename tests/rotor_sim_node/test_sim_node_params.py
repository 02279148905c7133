"""rotor_sim_node parameters: every value checked at set time under its ROS name, every
numeric descriptor ranged from the core's own ranges, start-up overrides coerced."""

from __future__ import annotations

import pytest
from rclpy.parameter import Parameter

from rotor_sim_node.gas_journal.params import RANGES as GAS_RANGES
from rotor_sim_node.gas_journal.params import GasJournalParams
from rotor_sim_node.models import model_param_specs
from rotor_sim_node.node import RotorSimNode
from rotorcm.bearings import GEOMETRY_RANGES
from rotorcm.errors import ParameterError
from rotorcm.ros.params import descriptor

FAST = [Parameter("sample_rate_hz", value=4000.0), Parameter("chunk_samples", value=400),
        Parameter("real_time_factor", value=0.0)]


@pytest.fixture
def sim(ros_graph):
    """A ball-bearing simulator node that is never spun (sets are applied in place)."""
    node = RotorSimNode(context=ros_graph.context,
                        parameter_overrides=[*FAST, Parameter("shaft_speed_hz", value=30)])
    ros_graph.nodes.append(node)  # destroyed by the graph, not added to its executor
    return node


def test_int_override_for_double_is_coerced(sim):
    """shaft_speed_hz:=30 (an int) starts the model at 30 Hz."""
    assert sim.get_parameter("shaft_speed_hz").value == 30.0
    assert sim._model.params.speed.shaft_speed_hz == 30.0


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("excitation_direction", "z", "x | y"),
    ("excitation_target", "nowhere", "journals | journal_left"),
])
def test_bad_excitation_rejected_and_later_change_accepted(sim, name, value, allowed):
    """Rejected at set time with the ROS name; a later valid change is then accepted."""
    res = sim.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and f"{name}={value!r}" in res.reason
    assert allowed in res.reason
    assert sim.get_parameter(name).value != value
    ok = sim.set_parameters([Parameter("excitation_frequency_hz", value=40.0),
                             Parameter("excitation_amplitude_n", value=2.0)])
    assert all(r.successful for r in ok), [r.reason for r in ok]
    assert sim._stream.excitation.frequency_hz == 40.0


def test_target_not_on_model_rejected_with_ros_name(ros_graph):
    """A gas-model target on the ball-bearing model, once the excitation is on: the reason
    names excitation_target, not the core's 'target'; the stream is unchanged."""
    node = RotorSimNode(context=ros_graph.context, parameter_overrides=FAST)
    ros_graph.nodes.append(node)
    res = node.set_parameters_atomically([Parameter("excitation_target", value="sleeve"),
                                          Parameter("excitation_amplitude_n", value=1.0)])
    assert not res.successful and "excitation_target='sleeve'" in res.reason, res.reason
    assert "journals | disc" in res.reason
    assert node._stream.excitation.amplitude_n == 0.0
    assert node.get_parameter("excitation_target").value == "journals"


def test_accepted_change_logged_with_old_and_new(sim, capfd):
    """Every accepted change is logged (old -> new); a rejected one is not."""
    assert sim.set_parameters([Parameter("eccentricity_m", value=1e-5)])[0].successful
    assert not sim.set_parameters([Parameter("eccentricity_m", value=1.0)])[0].successful
    err = capfd.readouterr().err
    assert "parameter eccentricity_m: 5e-05 -> 1e-05" in err, err
    assert "-> 1.0" not in err


def test_ball_bearing_descriptors_carry_core_ranges(sim):
    """radial_gap_m and the other bearing keys have the ranges BearingGeometry checks."""
    for key, rng in GEOMETRY_RANGES.items():
        d = sim.describe_parameter(key)
        r = d.integer_range[0] if rng.integer else d.floating_point_range[0]
        assert (r.from_value, r.to_value) == (rng.lo, rng.hi), key
    gap = sim.describe_parameter("radial_gap_m").floating_point_range[0]
    assert (gap.from_value, gap.to_value) == (0.0, 1e-3)
    res = sim.set_parameters([Parameter("contact_angle_rad", value=1.5707963267948966)])[0]
    assert not res.successful  # open bound, enforced by the callback


def test_every_numeric_parameter_has_a_range():
    """All numeric parameters of both models and the node get a descriptor range."""
    from rotor_sim_node.node import NODE_SPECS

    for specs in (model_param_specs("ball_bearing"), model_param_specs("gas_journal"),
                  NODE_SPECS):
        for spec in specs:
            if isinstance(spec.default, bool | str):
                continue
            d = descriptor(spec)
            r = d.integer_range if isinstance(spec.default, int) else d.floating_point_range
            assert r and spec.lo is not None and spec.hi is not None, spec.name


def test_gas_descriptor_ranges_are_the_checked_ones():
    """The 28 gas parameters: numeric ones ranged from RANGES, which the model enforces."""
    specs = {s.name: s for s in model_param_specs("gas_journal")}
    assert len(specs) == 28
    numeric = [n for n, s in specs.items() if not isinstance(s.default, bool | str)]
    assert sorted(numeric) == sorted(GAS_RANGES)
    for name in numeric:
        rng, spec = GAS_RANGES[name], specs[name]
        assert (spec.lo, spec.hi, spec.lo_open, spec.hi_open) == \
            (rng.lo, rng.hi, rng.lo_open, rng.hi_open), name
        outside = rng.hi + 1 if rng.integer else rng.hi * 1.5 + 1.0
        with pytest.raises(ParameterError, match=name):
            GasJournalParams().with_updates(**{name: outside})
