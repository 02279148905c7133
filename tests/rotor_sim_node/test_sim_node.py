"""rotor_sim_node in-process: contiguous stream, run-time parameters, reset, namespaces."""

from __future__ import annotations

import itertools
import threading

import pytest
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import ShaftReference, VibrationChunk
from std_srvs.srv import Trigger

from rotor_sim_node.node import RotorSimNode
from rotorcm.messages import decode_block, decode_shaft
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import wait_for

FAST = [Parameter("sample_rate_hz", value=4000.0), Parameter("chunk_samples", value=400),
        Parameter("real_time_factor", value=4.0), Parameter("machine_id", value="m1")]


class Collector:
    """Decoded displacement chunks and shaft references of one namespace."""

    def __init__(self, node, ns=""):
        self.blocks, self.shaft, self.lock = [], [], threading.Lock()
        node.create_subscription(VibrationChunk, f"{ns}vibration/displacement",
                                 lambda r: self._add(self.blocks, decode_block(r)),
                                 SENSOR_QOS, raw=True)
        node.create_subscription(ShaftReference, f"{ns}shaft/reference",
                                 lambda r: self._add(self.shaft, decode_shaft(r)),
                                 SENSOR_QOS, raw=True)

    def _add(self, where, item):
        with self.lock:
            where.append(item)

    def count(self):
        with self.lock:
            return len(self.blocks)


def _assert_contiguous(blocks, n=400, fs=4000.0):
    """Indexes advance by whole chunks and stamps follow the sample clock exactly.

    Best-effort transport may drop a chunk under load (the receiver sees the gap in the
    index); the publisher itself never skips or invents samples, so received chunks sit on
    one grid: (index - index0) is a multiple of n and stamp - stamp0 = (index - index0)/fs.
    """
    i0, t0 = blocks[0].first_sample_index, blocks[0].stamp_ns
    steps = [b.first_sample_index - a.first_sample_index for a, b in itertools.pairwise(blocks)]
    assert all(s > 0 and s % n == 0 for s in steps), steps
    for b in blocks:
        assert b.stamp_ns - t0 == round((b.first_sample_index - i0) / fs * 1e9)


def _sim(graph, extra=(), namespace=None):
    kw = {"namespace": namespace} if namespace else {}
    return graph.add(RotorSimNode(context=graph.context,
                                  parameter_overrides=[*FAST, *extra], **kw))


def test_stream_contiguous_with_keyphasor_and_param_change(ros_graph):
    """Indexes contiguous; stamps follow the sample clock; speed change reaches the stream."""
    sim = _sim(ros_graph)
    col = Collector(ros_graph.node("collector"))
    assert wait_for(lambda: col.count() >= 10, 60.0)
    res = sim.set_parameters([Parameter("shaft_speed_hz", value=25.0)])[0]
    assert res.successful, res.reason
    def changed():  # chunks queued before the change may still arrive first
        with col.lock:
            return bool(col.shaft) and col.shaft[-1].shaft_speed_hz == pytest.approx(25.0)

    assert wait_for(changed, 60.0)
    with col.lock:
        blocks, shaft = list(col.blocks), list(col.shaft)
    _assert_contiguous(blocks)
    assert blocks[0].channel_names[0] == "disc_x" and blocks[0].frame_id == "m1"
    assert shaft[0].shaft_speed_hz == pytest.approx(1000 / 60)
    assert shaft[-1].shaft_speed_hz == pytest.approx(25.0)


def test_invalid_parameter_rejected_node_keeps_publishing(ros_graph):
    """A bad fault value is rejected with the reason; publishing continues."""
    sim = _sim(ros_graph)
    col = Collector(ros_graph.node("collector"))
    assert wait_for(lambda: col.count() >= 3, 60.0)
    res = sim.set_parameters([Parameter("outer_waviness_order", value=0)])[0]
    assert not res.successful and "outer_waviness_order" in res.reason
    res = sim.set_parameters([Parameter("radial_gap_m", value=-1e-6)])[0]
    assert not res.successful and "radial_gap_m" in res.reason and "-1e-06" in res.reason
    n0 = col.count()
    assert wait_for(lambda: col.count() >= n0 + 3, 30.0)
    assert sim._model.params.bearing.radial_gap_m == 20e-6


def test_reset_service_keeps_indexes_contiguous(ros_graph):
    """~/reset restarts the model; published indexes and stamps stay contiguous."""
    _sim(ros_graph)
    helper = ros_graph.node("client")
    col = Collector(helper)
    assert wait_for(lambda: col.count() >= 3, 60.0)
    client = helper.create_client(Trigger, "/rotor_sim_node/reset")
    # generous waits: the reset re-solves the static equilibrium, slow on a loaded machine
    assert client.wait_for_service(timeout_sec=60.0)
    fut = client.call_async(Trigger.Request())
    assert wait_for(fut.done, 60.0) and fut.result().success
    n0 = col.count()
    assert wait_for(lambda: col.count() >= n0 + 3, 30.0)
    with col.lock:
        _assert_contiguous(list(col.blocks))


def test_two_namespaced_machines_independent(ros_graph):
    """Two simulators in /m1 and /m2 publish separate streams with their own speeds."""
    _sim(ros_graph, namespace="/m1")
    _sim(ros_graph, [Parameter("shaft_speed_hz", value=30.0)], namespace="/m2")
    helper = ros_graph.node("collector")
    c1, c2 = Collector(helper, "/m1/"), Collector(helper, "/m2/")
    assert wait_for(lambda: c1.count() >= 3 and c2.count() >= 3, 60.0)
    with c1.lock, c2.lock:
        assert c1.shaft[-1].shaft_speed_hz == pytest.approx(1000 / 60)
        assert c2.shaft[-1].shaft_speed_hz == pytest.approx(30.0)


def test_gas_journal_model_selectable(ros_graph):
    """model:=gas_journal streams rotor/sleeve channels at the model's step rate."""
    sim = ros_graph.add(RotorSimNode(context=ros_graph.context, parameter_overrides=[
        Parameter("model", value="gas_journal"), Parameter("sample_rate_hz", value=0.0),
        Parameter("chunk_samples", value=100), Parameter("real_time_factor", value=0.0)]))
    col = Collector(ros_graph.node("collector"))
    assert wait_for(lambda: col.count() >= 2, 120.0)
    with col.lock:
        b = col.blocks[0]
    assert b.channel_names == ("rotor_x", "rotor_y", "sleeve_x", "sleeve_y")
    assert b.sample_rate_hz == pytest.approx(200 * 1500.0 / (2 * 3.141592653589793))
    res = sim.set_parameters([Parameter("half_rotor_mass_kg", value=-1.0)])[0]
    assert not res.successful and "half_rotor_mass_kg" in res.reason


def test_sensors_parameter_publishes_acceleration(ros_graph):
    """sensors:=displacement,acceleration publishes vibration/acceleration (m/s^2) beside the
    displacement, and no velocity."""
    _sim(ros_graph, [Parameter("sensors", value="displacement,acceleration")])
    node = ros_graph.node("acc_collector")
    acc, vel, lock = [], [], threading.Lock()

    def add(where, raw):
        with lock:
            where.append(decode_block(raw))
    node.create_subscription(VibrationChunk, "vibration/acceleration",
                             lambda r: add(acc, r), SENSOR_QOS, raw=True)
    node.create_subscription(VibrationChunk, "vibration/velocity",
                             lambda r: add(vel, r), SENSOR_QOS, raw=True)
    assert wait_for(lambda: len(acc) >= 3, 60.0)
    with lock:
        assert acc[0].unit == "m/s^2" and acc[0].quantity.name == "ACCELERATION"
        assert not vel
