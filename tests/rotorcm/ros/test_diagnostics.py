"""rotorcm.ros.diagnostics: DiagnosticArray as diagnostic_updater builds it (byte levels)."""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.time import Time

from rotorcm.health import Level, Status
from rotorcm.ros.diagnostics import LEVEL_BYTES, level_of, to_array


@pytest.mark.parametrize("level", list(Level))
def test_levels_round_trip_through_the_byte_field(level):
    st = DiagnosticStatus()
    st.level = LEVEL_BYTES[level]
    assert isinstance(st.level, bytes) and level_of(st) is level


def test_one_status_array_carries_stamp_name_hardware_and_values():
    status = Status(Level.WARN, "awaiting confirmation (1 of 3 windows)",
                    (("shaft_hz", "25.00"), ("top", "unbalance")))
    msg = to_array(Time(seconds=12, nanoseconds=5), "fault_analyzer: m1", "", status)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 5)
    [st] = msg.status
    assert st.level == DiagnosticStatus.WARN and st.name == "fault_analyzer: m1"
    assert st.hardware_id == "none"  # an empty id is written as "none"
    assert st.message == "awaiting confirmation (1 of 3 windows)"
    assert [(kv.key, kv.value) for kv in st.values] == [("shaft_hz", "25.00"),
                                                        ("top", "unbalance")]
