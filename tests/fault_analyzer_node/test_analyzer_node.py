"""Simulator + analyzer nodes in one in-process graph (issue 6 behaviour).

Each test runs the real nodes faster than real time (``real_time_factor`` 4) at 5 kHz and
waits on wall-clock deadlines for the analyzer's fault report and ``/diagnostics``.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport, VibrationChunk

from fault_analyzer_node.node import FaultAnalyzerNode
from rotor_sim_node.node import RotorSimNode
from rotorcm.health import Level
from rotorcm.messages import encode_block
from rotorcm.ros.diagnostics import level_of
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import wait_for
from rotorcm.signals import Quantity, VibrationBlock

SIM = [Parameter("sample_rate_hz", value=5000.0), Parameter("chunk_samples", value=500),
       Parameter("real_time_factor", value=4.0)]
ANA = [Parameter("window_s", value=6.0), Parameter("hop_s", value=2.0),
       Parameter("spectrum_segment_s", value=6.0), Parameter("stale_timeout_s", value=2.0),
       Parameter("diagnostics_period_s", value=0.25)]


class Watch:
    """Collects fault reports and diagnostics of one namespace."""

    def __init__(self, node, ns: str = "") -> None:
        self.reports: list[FaultReport] = []
        self.status = []
        self.lock = threading.Lock()
        node.create_subscription(FaultReport, f"{ns}analysis/fault_report", self._rep, 10)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 50)
        self.ns = ns

    def _rep(self, msg) -> None:
        with self.lock:
            self.reports.append(msg)

    def _diag(self, msg) -> None:
        with self.lock:
            self.status.extend(msg.status)

    def top(self, n_last: int = 1) -> list[str]:
        with self.lock:
            return [r.hypotheses[0].fault_type if r.hypotheses else "healthy"
                    for r in self.reports[-n_last:]]

    def count(self) -> int:
        with self.lock:
            return len(self.reports)

    def last_status(self, name_part: str = ""):
        with self.lock:
            match = [s for s in self.status if name_part in s.name]
        return match[-1] if match else None


def _pair(graph, fault: dict, ns: str | None = None, machine: str = "m1", rtf: float = 4.0):
    kw = {"namespace": ns} if ns else {}
    sim = graph.add(RotorSimNode(context=graph.context, parameter_overrides=[
        *SIM, Parameter("machine_id", value=machine), Parameter("real_time_factor", value=rtf),
        *[Parameter(k, value=v) for k, v in fault.items()]], **kw))
    ana = graph.add(FaultAnalyzerNode(context=graph.context, parameter_overrides=[
        *ANA, Parameter("machine_id", value=machine)], **kw))
    return sim, ana


CASES = {
    "healthy": ({"eccentricity_m": 0.0}, "healthy"),
    "unbalance": ({"eccentricity_m": 5e-5}, "unbalance"),
    "inner_waviness": ({"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6,
                        "inner_waviness_order": 9}, "inner_race_waviness"),
    "inner_waviness_7": ({"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6,
                          "inner_waviness_order": 7}, "inner_race_waviness"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_live_diagnosis_reaches_injected_fault(ros_graph, case):
    """The latest fault reports name the injected fault; /diagnostics level matches."""
    fault, truth = CASES[case]
    _pair(ros_graph, fault)
    w = Watch(ros_graph.node("watch"))
    # from the 4th report on, the window no longer holds the start-up transient
    assert wait_for(lambda: w.count() >= 5, 120.0), "no fault reports"
    last = w.top(3)  # sliding windows: the majority of the latest three names the fault
    assert last.count(truth) >= 2, last
    st = w.last_status("bearing jis6306")
    assert st.name == "/fault_analyzer_node: bearing jis6306" and st.hardware_id == "m1"
    keys = {kv.key for kv in st.values}
    assert {"shaft speed (Hz)", "VC frequency (Hz)", "motion type", "top peaks"} <= keys
    expected = Level.OK if truth == "healthy" else Level.ERROR
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is expected, 10.0), st.message


def test_runtime_fault_change_followed_by_diagnosis(ros_graph):
    """Inner-race waviness first, then at run time unbalance: the diagnosis follows."""
    sim, _ = _pair(ros_graph, CASES["inner_waviness"][0])
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.top(1) == ["inner_race_waviness"], 120.0), w.top(3)
    res = sim.set_parameters([Parameter("inner_waviness_pmax_m", value=0.0),
                              Parameter("eccentricity_m", value=5e-5)])
    assert all(r.successful for r in res)
    bad = sim.set_parameters([Parameter("inner_waviness_order", value=0)])[0]
    assert not bad.successful and "inner_waviness_order" in bad.reason
    assert wait_for(lambda: w.top(2) == ["unbalance", "unbalance"], 120.0), w.top(3)


def test_stale_when_simulator_stops_and_recovery(ros_graph):
    """Removing the simulator from the graph gives STALE within the timeout; re-adding recovers."""
    sim, _ = _pair(ros_graph, CASES["unbalance"][0])
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.count() >= 1, 120.0)
    ros_graph.executor.remove_node(sim)
    # STALE also means "no verdict yet" (collecting the first window): wait for the timeout
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is Level.STALE
                    and "no input for" in w.last_status("jis6306").message, 15.0)
    ros_graph.executor.add_node(sim)
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is not Level.STALE, 30.0)


def test_two_namespaced_machines_diagnosed_independently(ros_graph):
    """/m1 healthy and /m2 unbalanced, each with its own analyzer and hardware id."""
    # two pairs on two cores: paced at 1.5x so neither falls behind (a dropped chunk
    # restarts a window)
    _pair(ros_graph, CASES["healthy"][0], ns="/m1", machine="m1", rtf=1.5)
    _pair(ros_graph, CASES["unbalance"][0], ns="/m2", machine="m2", rtf=1.5)
    node = ros_graph.node("watch")
    w1, w2 = Watch(node, "/m1/"), Watch(node, "/m2/")
    assert wait_for(lambda: w1.count() >= 4 and w2.count() >= 4, 120.0)
    assert w1.top(3).count("healthy") >= 2 and w2.top(3).count("unbalance") >= 2
    with w1.lock:
        hw = {s.hardware_id for s in w1.status}
    assert {"m1", "m2"} <= hw


def test_bad_input_is_skipped_and_node_keeps_running(ros_graph):
    """Garbage bytes, NaN chunks, zero-channel chunks and gaps are skipped with warnings;
    good data is analysed. (A dozen zero-channel chunks killed the analysis thread before
    issue 17: no report followed.) The status name is the fully qualified node name, the
    hardware id defaults to the namespace's (root: the default machine id)."""
    from rotorcm.messages import VIBRATION_TYPE, _cls, header
    from rotorcm.typestore import serialize

    ana = ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        *ANA, Parameter("shaft_speed_rpm", value=1200.0), Parameter("window_s", value=3.0),
        Parameter("spectrum_segment_s", value=3.0), Parameter("hop_s", value=0.5),
        Parameter("machine_id", value="machine")]))
    w = Watch(ros_graph.node("watch"))
    pub = ros_graph.node("feeder").create_publisher(VibrationChunk, "vibration/displacement",
                                                    SENSOR_QOS)
    assert wait_for(lambda: pub.get_subscription_count() >= 1, 10.0)
    fs, n = 2000.0, 200
    t = np.arange(60 * n) / fs
    x = 1e-6 * np.sin(2 * np.pi * 20.0 * t)
    for k in range(14):  # 3.5 s of zero-channel chunks: a full window
        empty = _cls(VIBRATION_TYPE)(header=header(k * 250_000_000, "s"), quantity=0,
                                     unit="m", sample_rate_hz=fs, first_sample_index=k * 500,
                                     samples_per_channel=500, channel_names=[],
                                     samples=np.zeros(0))
        pub.publish(serialize(empty, VIBRATION_TYPE))
        threading.Event().wait(0.01)

    def block(k, data):
        return encode_block(VibrationBlock(stamp_ns=int(k * n / fs * 1e9), frame_id="s",
                                           quantity=Quantity.DISPLACEMENT, unit="m",
                                           sample_rate_hz=fs, first_sample_index=k * n,
                                           channel_names=("x",), samples=data[None, :]))

    pub.publish(b"\x00\x01\x00\x00 definitely not a chunk")
    pub.publish(block(0, np.full(n, np.nan)))
    for k in range(60):
        if k != 5:  # a gap
            pub.publish(block(k, x[k * n:(k + 1) * n]))
        threading.Event().wait(0.01)
    assert wait_for(lambda: w.count() >= 1, 30.0), "good data after bad input was not analysed"
    assert ana.context.ok() and ana._worker.is_alive()
    with w.lock:
        assert w.reports[-1].shaft_hz == pytest.approx(20.0)
    st = w.last_status("jis6306")
    assert st.name == "/fault_analyzer_node: bearing jis6306" and st.hardware_id == "machine"
    # a parameter set to its current value keeps the window and the verdict; a change that
    # alters the analysis restarts the window but keeps the verdict, marked re-evaluating
    live = ana._live
    assert ana.set_parameters([Parameter("window_s", value=3.0)])[0].successful
    assert ana._live is live and "re-evaluating" not in ana._live.status(
        live.last_input_s).message
    assert ana.set_parameters([Parameter("window_s", value=2.9)])[0].successful
    assert ana._live is not live
    assert "re-evaluating: analysis parameters changed" in ana._live.status(
        live.last_input_s).message


def test_namespaced_default_machine_ids_give_distinct_statuses(ros_graph):
    """Two analyzers in /m1 and /m2 with the default machine_id: names and hardware ids
    differ (they were identical); with no input the status is STALE."""
    for ns in ("/m1", "/m2"):
        ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, namespace=ns,
                                        parameter_overrides=ANA))
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.last_status("/m1/") is not None
                    and w.last_status("/m2/") is not None, 15.0)
    s1, s2 = w.last_status("/m1/"), w.last_status("/m2/")
    assert s1.name == "/m1/fault_analyzer_node: bearing jis6306"
    assert s2.name == "/m2/fault_analyzer_node: bearing jis6306"
    assert (s1.hardware_id, s2.hardware_id) == ("m1", "m2")
    assert level_of(s1) is Level.STALE and "no input received yet" in s1.message
