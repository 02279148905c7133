"""Analyzer node with ``trend_db`` (issue 19): a velocity stream of known r.m.s. gives the
ISO 20816 levels in the FaultReport and /diagnostics, one trend row per analysed window, and
the alert alarm in /diagnostics."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import VibrationChunk

from fault_analyzer_node.node import FaultAnalyzerNode
from rotorcm.health import Level
from rotorcm.messages import encode_block
from rotorcm.ros.diagnostics import level_of
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import wait_for
from rotorcm.signals import Quantity, VibrationBlock
from rotorcm.trend.store import TrendStore


class Watch:
    """Fault reports and diagnostics seen by a test node."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rotorcm_msgs.msg import FaultReport

        self.reports: list = []
        self.status: list = []
        self.lock = threading.Lock()
        node.create_subscription(FaultReport, "analysis/fault_report", self._rep, 10)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 50)

    def _rep(self, msg) -> None:
        with self.lock:
            self.reports.append(msg)

    def _diag(self, msg) -> None:
        with self.lock:
            self.status.extend(msg.status)

    def count(self) -> int:
        with self.lock:
            return len(self.reports)

    def last_status(self, name_part: str):
        with self.lock:
            match = [s for s in self.status if name_part in s.name]
        return match[-1] if match else None

V_RMS_MM_S = 3.5  # zone C of group 2 rigid (B/C 2.8, C/D 4.5 mm/s): the alert alarm


def test_trend_db_rows_levels_and_alarm(ros_graph, tmp_path):
    db = tmp_path / "trend.sqlite"
    ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        Parameter("vibration_topic", value="vibration/velocity"),
        Parameter("shaft_speed_rpm", value=1200.0), Parameter("window_s", value=3.0),
        Parameter("spectrum_segment_s", value=3.0), Parameter("hop_s", value=1.0),
        Parameter("diagnostics_period_s", value=0.25), Parameter("stale_timeout_s", value=5.0),
        Parameter("machine_id", value="fan-1"), Parameter("trend_db", value=str(db)),
        Parameter("alarm_persistence", value=1)]))
    w = Watch(ros_graph.node("watch"))
    pub = ros_graph.node("feeder").create_publisher(VibrationChunk, "vibration/velocity",
                                                    SENSOR_QOS)
    assert wait_for(lambda: pub.get_subscription_count() >= 1, 10.0)
    fs, n = 2000.0, 200
    rng = np.random.default_rng(5)
    t = np.arange(60 * n) / fs
    v = (V_RMS_MM_S * 1e-3 * math.sqrt(2) * np.sin(2 * np.pi * 20.0 * t)
         + 1e-6 * rng.standard_normal(t.size))
    for k in range(60):
        pub.publish(encode_block(VibrationBlock(
            stamp_ns=int(k * n / fs * 1e9), frame_id="s", quantity=Quantity.VELOCITY, unit="m/s",
            sample_rate_hz=fs, first_sample_index=k * n, channel_names=("x",),
            samples=v[None, k * n:(k + 1) * n])))
        threading.Event().wait(0.01)
    assert wait_for(lambda: w.count() >= 2, 60.0), "no fault report"
    with w.lock:
        rep = w.reports[-1]
    assert rep.iso20816_zone == "C" and rep.iso20816_channel == "x"
    assert (rep.iso20816_machine_group, rep.iso20816_foundation) == ("group2", "rigid")
    assert rep.velocity_rms_m_s == pytest.approx(V_RMS_MM_S * 1e-3, rel=0.02)
    assert (rep.velocity_band_low_hz, rep.velocity_band_high_hz) == (10.0, 1000.0)
    assert list(rep.level_channels) == ["x"]
    assert rep.channel_velocity_rms_m_s[0] == pytest.approx(rep.velocity_rms_m_s)
    assert math.isnan(rep.channel_displacement_pp_m[0])  # not a shaft probe

    def alarmed():
        st = w.last_status("jis6306")
        return st is not None and {kv.key: kv.value for kv in st.values}.get("alarm") == "alert"

    assert wait_for(alarmed, 10.0)
    st = w.last_status("jis6306")
    values = {kv.key: kv.value for kv in st.values}
    assert float(values["velocity RMS 10-1000 Hz (mm/s)"]) == pytest.approx(V_RMS_MM_S,
                                                                            rel=0.02)
    assert values["ISO 20816 zone"].startswith("C (group2, rigid")
    assert "alert 2.8 mm/s (absolute)" in values["alarm explanation"]
    assert level_of(st) in (Level.WARN, Level.ERROR) and "alarm alert" in st.message
    with TrendStore(db) as s:  # WAL: read beside the node's writer
        rows = s.rows("fan-1")
    assert len(rows) >= w.count() >= 2
    assert all(r.zone == "C" for r in rows)
