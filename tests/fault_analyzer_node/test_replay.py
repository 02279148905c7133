"""Example bags replayed with /clock into the analyzer node under use_sim_time.

The live diagnosis must equal the offline one (``rotorcm analyze``, recorded in each bag's
``expected.json`` by ``rotorcm bags``), and the outputs carry the bag's (simulated) time.
"""

from __future__ import annotations

import json
import threading

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport

from fault_analyzer_node.node import FaultAnalyzerNode
from rotorcm.apps.cli.bags import CATALOG, WINDOW_S, topic_of
from rotorcm.bag import BagReader
from rotorcm.messages import time_to_ns
from rotorcm.paths import repo_root
from rotorcm.ros.player import Player
from rotorcm.ros.testing import wait_for

BAGS = repo_root() / "bags"
CASES = [ex for ex in CATALOG if ex.name in ("healthy", "inner_waviness", "unbalance",
                                            "outer_waviness", "outer_spall")]


@pytest.mark.parametrize("example", CASES, ids=[e.name for e in CASES])
def test_replayed_bag_gives_offline_diagnosis(ros_graph, example):
    """Player --clock -> analyzer (use_sim_time): same top hypothesis as rotorcm analyze
    (outer-race waviness with the healthy bag as ``baseline_bag``, as offline)."""
    bag = BAGS / example.name
    expected = json.loads((bag / "expected.json").read_text())["diagnosis"]
    want = expected["faults"][0]["type"] if expected["faults"] else "healthy"
    with BagReader(bag) as r:
        start_ns, end_ns = r.start_ns, r.end_ns
    ana = ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        Parameter("use_sim_time", value=True),
        Parameter("vibration_topic", value=topic_of(example).lstrip("/")),
        Parameter("window_s", value=(end_ns - start_ns) * 1e-9 - 0.2),
        Parameter("hop_s", value=1.0), Parameter("spectrum_segment_s", value=WINDOW_S),
        Parameter("machine_id", value="jis6306_rotor"),
        Parameter("rotor_model", value="jis6306"),  # as offline: the bags carry this rotor
        Parameter("baseline_bag", value=str(BAGS / example.baseline) if example.baseline
                  else "")]))
    reports: list[FaultReport] = []
    diag_stamps: list[int] = []
    lock = threading.Lock()
    watch = ros_graph.node("watch")
    watch.create_subscription(FaultReport, "analysis/fault_report",
                              lambda m: (lock.acquire(), reports.append(m), lock.release()), 10)
    watch.create_subscription(DiagnosticArray, "/diagnostics",
                              lambda m: diag_stamps.append(time_to_ns(m.header.stamp)), 10)
    player = ros_graph.add(Player(bag, rate=2.0, clock_hz=100.0, context=ros_graph.context,
                                  topics=[topic_of(example), "/shaft/reference"]))
    assert player.wait_for_subscribers(10.0)
    stats = player.play()
    assert stats.clock_messages > 0
    assert wait_for(lambda: len(reports) >= 1, 30.0), "no fault report from the replay"
    with lock:
        report = reports[-1]
    got = report.hypotheses[0].fault_type if report.hypotheses else "healthy"
    assert got == want, [(h.fault_type, h.confidence) for h in report.hypotheses]
    if want == "unbalance":  # measured from the disc's force balance, live as offline
        assert "disc eccentricity 50.0 µm" in report.hypotheses[0].evidence
    assert start_ns <= time_to_ns(report.header.stamp) <= end_ns + 1_000_000_000
    assert ana.get_clock().now().nanoseconds >= start_ns
    assert any(start_ns <= s <= end_ns + 2_000_000_000 for s in diag_stamps)


def test_bad_baseline_bag_is_rejected_and_node_keeps_running(ros_graph, tmp_path):
    """A missing or unusable baseline bag is refused naming the parameter; a good one is
    taken at run time (allowed, from under baseline_dir, loaded in the background)."""
    ana = ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        Parameter("allow_runtime_reconfigure", value=True),
        Parameter("baseline_dir", value=str(BAGS))]))
    for bad in (str(tmp_path / "no_such_bag"), str(BAGS / "healthy" / "metadata.yaml"),
                "no_such_bag"):
        res = ana.set_parameters([Parameter("baseline_bag", value=bad)])[0]
        assert not res.successful and "baseline_bag" in res.reason, res.reason
    assert ana.get_parameter("baseline_bag").value == ""
    ok = ana.set_parameters([Parameter("baseline_bag", value=str(BAGS / "healthy"))])[0]
    assert ok.successful, ok.reason
    assert wait_for(lambda: ana._live.baseline is not None, 60.0)
    assert ana._live.baseline.shaft_hz == pytest.approx(25.0)
    assert ana.context.ok()
