"""rotor_sim_node as a managed node, driven through its lifecycle services from a plain
rclpy client; and the optional topics (/clock, excitation/force) advertised only when used."""

from __future__ import annotations

import threading

from rclpy.parameter import Parameter
from rotorcm_msgs.msg import VibrationChunk

from rotor_sim_node.node import ManagedRotorSimNode, RotorSimNode
from rotorcm.messages import decode_block
from rotorcm.ros.main import split_managed_flag
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import LifecycleClient, advertised, wait_for

FAST = [Parameter("sample_rate_hz", value=4000.0), Parameter("chunk_samples", value=400),
        Parameter("real_time_factor", value=4.0)]
N = 400
QUIET_S = 0.6  # 24 chunks would arrive in this time if anything were published


class Blocks:
    def __init__(self, node):
        self.items, self.lock = [], threading.Lock()
        node.create_subscription(VibrationChunk, "vibration/displacement", self._add,
                                 SENSOR_QOS, raw=True)

    def _add(self, raw):
        with self.lock:
            self.items.append(decode_block(raw))

    def count(self):
        with self.lock:
            return len(self.items)


def _quiet(blocks, seconds=QUIET_S):
    """No chunk arrives for ``seconds`` (a wait that must time out)."""
    n0 = blocks.count()
    return not wait_for(lambda: blocks.count() > n0, seconds)


def test_transitions_gate_publishing_and_keep_the_stream_contiguous(ros_graph):
    """unconfigured: nothing advertised; inactive: advertised, nothing published; active:
    chunks stamped from the activation on; deactivate: nothing more; re-activate: indexes
    continue on the chunk grid; cleanup: withdrawn; shutdown: finalized."""
    sim = ros_graph.add(ManagedRotorSimNode(context=ros_graph.context,
                                            parameter_overrides=FAST))
    helper = ros_graph.node("lifecycle_client")
    blocks = Blocks(helper)
    lc = LifecycleClient(helper, "/rotor_sim_node")
    assert lc.state() == "unconfigured"
    assert "/vibration/displacement" not in advertised(helper, "rotor_sim_node")
    assert _quiet(blocks)
    assert lc.change("configure") and lc.state() == "inactive"
    assert wait_for(lambda: {"/vibration/displacement", "/vibration/velocity",
                             "/shaft/reference"} <= advertised(helper, "rotor_sim_node"), 10.0)
    assert _quiet(blocks) and blocks.count() == 0
    t_activate_ns = helper.get_clock().now().nanoseconds
    assert lc.change("activate") and lc.state() == "active"
    assert wait_for(lambda: blocks.count() >= 5, 60.0)
    with blocks.lock:  # the stream's clock starts at the first activation, not at configure
        assert blocks.items[0].first_sample_index == 0
        assert blocks.items[0].stamp_ns >= t_activate_ns
    assert lc.change("deactivate") and lc.state() == "inactive"
    wait_for(lambda: False, 0.2)  # chunks already in transport may still land
    assert _quiet(blocks)
    with blocks.lock:
        last = blocks.items[-1].first_sample_index
    n_before = blocks.count()
    assert lc.change("activate")
    assert wait_for(lambda: blocks.count() >= n_before + 3, 60.0)
    with blocks.lock:
        resumed = blocks.items[n_before].first_sample_index
    assert resumed > last and (resumed - last) % N == 0  # no sample skipped or invented
    assert lc.change("deactivate") and lc.change("cleanup") and lc.state() == "unconfigured"
    assert sim._stream is None
    assert wait_for(lambda: "/vibration/displacement" not in advertised(helper,
                                                                        "rotor_sim_node"), 10.0)
    assert lc.change("shutdown") and lc.state() == "finalized"


def test_configure_refusing_the_parameters_stays_unconfigured(ros_graph, capfd):
    """A parameter set the model refuses fails configure with the reason logged; the node
    stays unconfigured and publishes nothing."""
    ros_graph.add(ManagedRotorSimNode(context=ros_graph.context, parameter_overrides=[
        *FAST, Parameter("sensors", value="displacement,strain")]))
    helper = ros_graph.node("lifecycle_client")
    lc = LifecycleClient(helper, "/rotor_sim_node")
    assert not lc.change("configure")
    assert lc.state() == "unconfigured"
    assert "configure failed" in capfd.readouterr().err
    assert "/vibration/displacement" not in advertised(helper, "rotor_sim_node")


def test_unconfigured_sets_are_checked_and_used_by_configure(ros_graph):
    """Unconfigured, a set is checked against the specs (out of range refused) and the
    accepted values build the model at configure."""
    sim = ManagedRotorSimNode(context=ros_graph.context, parameter_overrides=FAST)
    ros_graph.nodes.append(sim)
    assert not sim.set_parameters([Parameter("shaft_speed_hz", value=-5.0)])[0].successful
    assert sim.set_parameters([Parameter("shaft_speed_hz", value=22.0)])[0].successful
    assert sim.trigger_configure().name == "SUCCESS"  # in place: the node is not spun
    assert sim._model.params.speed.shaft_speed_hz == 22.0


def _sees(node, topic, present):
    return wait_for(lambda: (topic in advertised(node, "rotor_sim_node")) is present, 10.0)


def test_clock_and_force_advertised_only_when_used(ros_graph):
    """Default: neither /clock nor excitation/force; publish_clock and an excitation
    advertise them, turning them off withdraws them."""
    sim = RotorSimNode(context=ros_graph.context, parameter_overrides=FAST)
    ros_graph.nodes.append(sim)  # not spun: the graph API sees its own publishers
    assert _sees(sim, "/shaft/reference", True)
    assert _sees(sim, "/clock", False) and _sees(sim, "/excitation/force", False)
    assert sim.set_parameters([Parameter("publish_clock", value=True)])[0].successful
    assert _sees(sim, "/clock", True)
    assert sim.set_parameters([Parameter("excitation_amplitude_n", value=2.0)])[0].successful
    assert _sees(sim, "/excitation/force", True)
    assert sim.set_parameters([Parameter("excitation_frequency_hz", value=40.0)])[0].successful
    assert _sees(sim, "/excitation/force", True)
    assert sim.set_parameters([Parameter("excitation_amplitude_n", value=0.0),
                               Parameter("publish_clock", value=False)])[0].successful
    assert _sees(sim, "/clock", False) and _sees(sim, "/excitation/force", False)
    started = RotorSimNode(context=ros_graph.context, namespace="/m2", parameter_overrides=[
        *FAST, Parameter("publish_clock", value=True),
        Parameter("excitation_amplitude_n", value=1.0)])
    ros_graph.nodes.append(started)
    assert wait_for(lambda: {"/clock", "/m2/excitation/force"} <= advertised(
        started, "rotor_sim_node", "/m2"), 10.0)


def test_managed_flag_is_taken_before_the_ros_arguments_only():
    assert split_managed_flag(["x"]) == (False, ["x"])
    assert split_managed_flag(["x", "--managed"]) == (True, ["x"])
    assert split_managed_flag(["x", "--ros-args", "-p", "y:=--managed"]) == (
        False, ["x", "--ros-args", "-p", "y:=--managed"])
