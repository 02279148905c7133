"""rotorcm.ros.lifecycle: managed nodes brought up in order through their services."""

from __future__ import annotations

import pytest
from rclpy.parameter import Parameter

from fault_analyzer_node.node import ManagedFaultAnalyzerNode
from rotor_sim_node.node import ManagedRotorSimNode
from rotorcm.apps.cli.launch import LIFECYCLE_STATES
from rotorcm.ros.lifecycle import STEPS, LifecycleClient, LifecycleError, bring_up

SIM = [Parameter("sample_rate_hz", value=4000.0), Parameter("chunk_samples", value=400),
       Parameter("real_time_factor", value=1.0)]


def test_bring_up_in_order_to_the_target_state(ros_graph):
    ros_graph.add(ManagedRotorSimNode(context=ros_graph.context, namespace="/m1",
                                      parameter_overrides=SIM))
    ros_graph.add(ManagedFaultAnalyzerNode(context=ros_graph.context, namespace="/m1"))
    helper = ros_graph.node("manager")
    lines = []
    bring_up(helper, ["/m1/rotor_sim_node", "/m1/fault_analyzer_node"], state="inactive",
             say=lines.append)
    assert lines == ["/m1/rotor_sim_node: inactive", "/m1/fault_analyzer_node: inactive"]
    lines.clear()
    sim = LifecycleClient(helper, "/m1/rotor_sim_node")
    assert sim.change("activate") and sim.change("deactivate") and sim.change("cleanup")
    bring_up(helper, ["/m1/rotor_sim_node"], say=lines.append)
    assert lines == ["/m1/rotor_sim_node: active"]


def test_refused_transition_and_missing_node_are_errors(ros_graph):
    ros_graph.add(ManagedFaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        Parameter("hop_s", value=9.0)]))
    helper = ros_graph.node("manager")
    with pytest.raises(LifecycleError, match="/fault_analyzer_node: transition configure "
                                             "failed \\(state unconfigured"):
        bring_up(helper, ["/fault_analyzer_node"], say=print)
    with pytest.raises(LifecycleError, match="/nowhere/change_state not available"):
        bring_up(helper, ["/nowhere"], timeout_s=0.5, say=print)


def test_cli_states_are_the_lifecycle_steps():
    assert set(LIFECYCLE_STATES) == set(STEPS)
