"""fault_analyzer_node as a managed node, driven through its lifecycle services from a plain
rclpy client: nothing is published (/diagnostics included) before activate or after
deactivate; activate subscribes and analyses."""

from __future__ import annotations

import threading

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport, VibrationChunk

from fault_analyzer_node.node import ManagedFaultAnalyzerNode
from rotorcm.messages import encode_block
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import LifecycleClient, advertised, wait_for
from rotorcm.signals import Quantity, VibrationBlock

FS, N, F_S = 2000.0, 200, 20.0
ANA = [Parameter("shaft_speed_rpm", value=60 * F_S), Parameter("window_s", value=3.0),
       Parameter("spectrum_segment_s", value=3.0), Parameter("hop_s", value=0.5),
       Parameter("diagnostics_period_s", value=0.05), Parameter("machine_id", value="m1")]
QUIET_S = 0.5  # ten statuses would arrive in this time if anything were published


class Outputs:
    def __init__(self, node):
        self.diag, self.reports, self.lock = [], [], threading.Lock()
        node.create_subscription(DiagnosticArray, "/diagnostics",
                                 lambda m: self._add(self.diag, m), 50)
        node.create_subscription(FaultReport, "analysis/fault_report",
                                 lambda m: self._add(self.reports, m), 10)

    def _add(self, where, msg):
        with self.lock:
            where.append(msg)

    def total(self):
        with self.lock:
            return len(self.diag) + len(self.reports)


def _quiet(out):
    n0 = out.total()
    return not wait_for(lambda: out.total() > n0, QUIET_S)


def _chunk(k):
    t = (k * N + np.arange(N)) / FS
    x = 1e-6 * np.sin(2 * np.pi * F_S * t)
    return encode_block(VibrationBlock(
        stamp_ns=int(k * N / FS * 1e9), frame_id="s", quantity=Quantity.DISPLACEMENT,
        unit="m", sample_rate_hz=FS, first_sample_index=k * N, channel_names=("x",),
        samples=x[None, :]))


def _subscribed(node):
    try:
        return {t for t, _ in node.get_subscriber_names_and_types_by_node(
            "fault_analyzer_node", "/")}
    except Exception:
        return set()


def test_transitions_gate_analysis_and_diagnostics(ros_graph):
    ros_graph.add(ManagedFaultAnalyzerNode(context=ros_graph.context, parameter_overrides=ANA))
    helper = ros_graph.node("lifecycle_client")
    out = Outputs(helper)
    pub = helper.create_publisher(VibrationChunk, "vibration/displacement", SENSOR_QOS)
    lc = LifecycleClient(helper, "/fault_analyzer_node")
    assert lc.state() == "unconfigured" and _quiet(out)
    assert lc.change("configure") and lc.state() == "inactive"
    assert wait_for(lambda: {"/diagnostics", "/analysis/fault_report"}
                    <= advertised(helper, "fault_analyzer_node"), 10.0)
    assert "/vibration/displacement" not in _subscribed(helper)
    assert _quiet(out) and out.total() == 0
    assert lc.change("activate") and lc.state() == "active"
    assert wait_for(lambda: "/vibration/displacement" in _subscribed(helper), 10.0)
    assert wait_for(lambda: pub.get_subscription_count() >= 1, 10.0)
    assert wait_for(lambda: len(out.diag) >= 2, 10.0)
    with out.lock:
        st = out.diag[-1].status[0]
    assert st.name == "/fault_analyzer_node: bearing jis6306" and st.hardware_id == "m1"
    for k in range(40):  # 4 s of a 20 Hz line: windows of 60 turns analysed
        pub.publish(_chunk(k))
        threading.Event().wait(0.01)
    assert wait_for(lambda: len(out.reports) >= 1, 60.0), "activate did not start the analysis"
    with out.lock:
        assert out.reports[-1].shaft_hz == F_S
    assert lc.change("deactivate") and lc.state() == "inactive"
    wait_for(lambda: False, 0.2)  # messages already in transport may still land
    for k in range(40, 80):
        pub.publish(_chunk(k))
    assert _quiet(out)
    assert wait_for(lambda: "/vibration/displacement" not in _subscribed(helper), 10.0)
    n0 = out.total()
    assert lc.change("activate") and wait_for(lambda: out.total() > n0, 10.0)  # re-activated
    assert lc.change("deactivate") and lc.change("cleanup") and lc.state() == "unconfigured"
    assert wait_for(lambda: "/diagnostics" not in advertised(helper, "fault_analyzer_node"),
                    10.0)
    assert lc.change("shutdown") and lc.state() == "finalized"


def test_configure_with_refused_parameters_stays_unconfigured(ros_graph, capfd):
    """hop_s > window_s: configure fails with the reason logged; nothing is advertised."""
    ros_graph.add(ManagedFaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        *ANA, Parameter("hop_s", value=4.0)]))
    helper = ros_graph.node("lifecycle_client")
    lc = LifecycleClient(helper, "/fault_analyzer_node")
    assert not lc.change("configure") and lc.state() == "unconfigured"
    assert "configure failed" in capfd.readouterr().err
    assert "/diagnostics" not in advertised(helper, "fault_analyzer_node")


def test_unconfigured_sets_checked_then_built_at_configure(ros_graph):
    ana = ManagedFaultAnalyzerNode(context=ros_graph.context, parameter_overrides=ANA)
    ros_graph.nodes.append(ana)
    bad = ana.set_parameters([Parameter("hop_s", value=3.5)])[0]
    assert not bad.successful and "hop_s" in bad.reason
    assert ana.set_parameters([Parameter("window_s", value=4.0)])[0].successful
    assert ana.trigger_configure().name == "SUCCESS"
    assert ana._live.buffer.window_s == 4.0
    assert ana.trigger_cleanup().name == "SUCCESS" and ana._runtime is None
