"""Test-wide set-up: ROS environment for in-process graphs and the ``ros_graph`` fixture."""

from __future__ import annotations

import os

# Before anything imports rclpy: check message field types (turns the byte-typed
# DiagnosticStatus.level trap into an AssertionError) and keep DDS traffic local.
os.environ.setdefault("ROS_PYTHON_CHECK_FIELDS", "1")
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import pytest


@pytest.fixture
def ros_graph():
    """A started :class:`rotorcm.ros.testing.RosGraph`; torn down (thread joined) after the test."""
    from rotorcm.ros.testing import RosGraph

    graph = RosGraph().start()
    try:
        yield graph
    finally:
        graph.close()


# FaultHypothesis before issue 16 gave it the size fields (git show 126affc:msgs_schema/msg/
# FaultHypothesis.msg, comments left out: they are not part of the definition)
OLD_HYPOTHESIS = "string fault_type\nfloat32 confidence\nfloat32 severity\nstring evidence\n"
OLD_REPORT_TOPIC = "/analysis/fault_report"


@pytest.fixture
def old_report_bag(tmp_path):
    """A FaultReport bag as the suite wrote it before the size fields (issue 16): the old
    schema text and two payloads laid out by the old definition (hypotheses
    inner_race_waviness 0.9 'BPFI' and unbalance 0.4 '1X', one peak at 98.5 Hz on disc_x,
    header stamp 5 s) on ``/analysis/fault_report``. Returns the bag's path."""
    import numpy as np
    import rosbags.typesys as ts

    from rotorcm.bag import BagWriter
    from rotorcm.bag.schemas import Schema
    from rotorcm.messages import FAULT_REPORT_TYPE
    from rotorcm.paths import msgs_dir

    old = ts.get_typestore(ts.Stores.ROS2_JAZZY)
    types = {}
    for f in sorted((msgs_dir() / "msg").glob("*.msg")):
        text = OLD_HYPOTHESIS if f.stem == "FaultHypothesis" else f.read_text("utf-8")
        types.update(ts.get_types_from_msg(text, f"rotorcm_msgs/msg/{f.stem}"))
    old.register(types)
    hyp, peak = old.types["rotorcm_msgs/msg/FaultHypothesis"], \
        old.types["rotorcm_msgs/msg/SpectralPeak"]
    report = old.types[FAULT_REPORT_TYPE]
    header = old.types["std_msgs/msg/Header"](
        stamp=old.types["builtin_interfaces/msg/Time"](sec=5, nanosec=0), frame_id="disc")
    defaults = {n: (np.zeros(0) if "channel_" in n else "" if t[1][0] == "string" else 0.0)
                for n, t in old.fielddefs[FAULT_REPORT_TYPE][1]
                if n not in ("header", "hypotheses", "peaks", "level_channels")}
    msg = report(header=header, hypotheses=[
        hyp(fault_type="inner_race_waviness", confidence=0.9, severity=0.5, evidence="BPFI"),
        hyp(fault_type="unbalance", confidence=0.4, severity=0.2, evidence="1X")],
        peaks=[peak(frequency_hz=98.5, amplitude=1e-6, label="BPFI", spectrum="amplitude",
                    channel="disc_x")], level_channels=[], **defaults)
    raw = bytes(old.serialize_cdr(msg, FAULT_REPORT_TYPE))
    text, _ = old.generate_msgdef(FAULT_REPORT_TYPE, ros_version=2)
    path = tmp_path / "old_report_bag"
    with BagWriter(path) as w:
        w.add_topic(OLD_REPORT_TOPIC, FAULT_REPORT_TYPE,
                    schema=Schema(FAULT_REPORT_TYPE, "ros2msg", text, ""))
        w.write(OLD_REPORT_TOPIC, 1, raw)
        w.write(OLD_REPORT_TOPIC, 2, raw)
    return path
