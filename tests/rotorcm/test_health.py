"""Diagnosis -> diagnostic status mapping, tested without spinning (ros/diagnostics style)."""

from __future__ import annotations

import re

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.time import Time

from rotorcm.errors import ParameterError
from rotorcm.health import HealthPolicy, Level, stale_status, status_from_diagnosis
from rotorcm.ros.diagnostics import level_of, to_array

BASE = {"shaft_hz": 16.667, "vc_hz": 51.41, "motion": "period-1",
        "peaks": [{"freq_hz": 51.41, "amplitude": 1e-6, "label": "VC"}]}


def test_healthy_is_ok_with_units_in_keys():
    """No hypothesis -> OK; values carry shaft and VC frequency with units."""
    st = status_from_diagnosis({**BASE, "faults": []})
    assert st.level is Level.OK and "healthy" in st.message
    values = dict(st.values)
    assert values["shaft speed (Hz)"] == "16.667" and values["VC frequency (Hz)"] == "51.410"
    assert "VC@51.41Hz" in values["top peaks"]


@pytest.mark.parametrize(("conf", "level"), [(0.2, Level.OK), (0.45, Level.WARN),
                                             (0.6, Level.ERROR), (0.95, Level.ERROR)])
def test_levels_follow_confidence(conf, level):
    """Below warn: OK; between: WARN (suspected); at/above confirm: ERROR (confirmed)."""
    fault = {"type": "outer_race_defect", "confidence": conf, "severity": 0.5,
             "evidence": "BPFO x3 in envelope"}
    st = status_from_diagnosis({**BASE, "faults": [fault]})
    assert st.level is level
    if level is not Level.OK:
        assert st.message.startswith("outer_race_defect")
        assert dict(st.values)["evidence"] == "BPFO x3 in envelope"


def test_stale_message():
    """STALE names the age and the timeout."""
    st = stale_status(7.25, 5.0)
    assert st.level is Level.STALE and "7.2 s" in st.message and "timeout 5 s" in st.message
    assert stale_status(None, 5.0).message.startswith("no input received yet")


def test_policy_validation():
    """confirm below warn is rejected naming the parameter."""
    with pytest.raises(ParameterError, match="confirm_confidence"):
        HealthPolicy(warn_confidence=0.5, confirm_confidence=0.4)


@pytest.mark.parametrize("level", list(Level))
def test_array_uses_byte_level_constants(level):
    """The DiagnosticArray carries the byte constant (checked by ROS_PYTHON_CHECK_FIELDS)."""
    from rotorcm.health import Status

    arr = to_array(Time(seconds=12, nanoseconds=5), "analyzer: bearing jis6306", "m1",
                   Status(level, "msg", (("k (Hz)", "1.0"),)))
    st = arr.status[0]
    assert isinstance(st.level, bytes) and level_of(st) is level
    assert st.level == [DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                        DiagnosticStatus.STALE][int(level)]
    assert (arr.header.stamp.sec, arr.header.stamp.nanosec) == (12, 5)
    assert st.hardware_id == "m1" and st.values[0].key == "k (Hz)"


def test_no_verdict_yet_is_stale_not_ok():
    """Collecting the first window said OK: nothing is known about the machine yet."""
    from rotorcm.health import collecting_status

    st = collecting_status(1.5, 4.0)
    assert st.level is Level.STALE and "1.5 of 4 s buffered" in st.message


def test_previous_verdict_keeps_its_level_and_is_marked():
    """A confirmed fault from before a window restart stays ERROR, marked re-evaluating."""
    from rotorcm.health import previous_verdict_status

    fault = {"type": "unbalance", "confidence": 0.9, "severity": 0.5, "evidence": "1X"}
    old = status_from_diagnosis({**BASE, "faults": [fault]})
    st = previous_verdict_status(old, "window restarted (sample-index gap)", 3.25)
    assert st.level is Level.ERROR and st.message.startswith("unbalance confirmed")
    assert "[previous verdict; re-evaluating: window restarted (sample-index gap), verdict " \
           "3.2 s old]" in st.message
    assert dict(st.values)["verdict"].startswith("previous") and dict(st.values)["evidence"]


def test_sensor_and_analysis_failures_are_errors_without_verdict():
    from rotorcm.health import analysis_failed_status, no_verdict_status, sensor_fault_status

    st = sensor_fault_status("sensor fault: x: flat line (RMS 0 m)")
    assert st.level is Level.ERROR and dict(st.values)["fault verdict"].startswith("none")
    st = analysis_failed_status("ValueError: boom")
    assert st.level is Level.ERROR and st.message == "analysis failed: ValueError: boom"
    assert no_verdict_status("too short").level is Level.WARN


@pytest.mark.parametrize(("machine", "ns", "expected"), [
    ("machine", "/m1", "m1"), ("machine", "/plant/m2", "plant/m2"), ("machine", "/", "machine"),
    ("pump7", "/m1", "pump7"), ("", "/m3", "m3")])
def test_hardware_id_defaults_to_the_namespace(machine, ns, expected):
    from rotorcm.health import hardware_id

    assert hardware_id(machine, ns, default="machine") == expected


def test_every_numeric_value_names_its_unit():
    """Confidence and severity say (0-1), the runner-up confidences too, the estimated
    eccentricity (µm) and balance grade (mm/s), the waviness order (lobes); no key without
    a unit holds a number."""
    faults = [{"type": "inner_race_waviness", "confidence": 0.8, "severity": 0.4,
               "evidence": "VC±N", "wave_order": 9},
              {"type": "unbalance", "confidence": 0.45, "severity": 0.2, "evidence": "1X"}]
    st = status_from_diagnosis({**BASE, "faults": faults,
                                "unbalance": {"eccentricity_m": 2.5e-5, "grade_mm_s": 2.618}})
    values = dict(st.values)
    assert values["confidence (0-1)"] == "0.80" and values["severity (0-1)"] == "0.40"
    assert values["also: unbalance, confidence (0-1)"] == "0.45"
    assert values["estimated eccentricity (µm)"] == "25.00"
    assert values["balance grade G (mm/s)"] == "2.62"
    assert values["waviness order (lobes)"] == "9"
    assert "confidence" not in values and "severity" not in values
    healthy = dict(status_from_diagnosis({**BASE, "faults": []}).values)
    assert healthy["confidence (0-1)"] == "n/a"
    number = re.compile(r"[-+]?\d+(\.\d+)?")
    for key, value in (*st.values, *healthy.items()):
        if number.fullmatch(value):
            assert re.search(r"\(.+\)$", key), key


def test_level_values_carry_the_iso_zone_and_units():
    """Issue 19: the worst channel's velocity RMS in its band, the zone, its other levels."""
    diag = {**BASE, "faults": [],
            "iso20816": {"zone": "C", "machine_group": "group2", "foundation": "rigid",
                         "velocity_rms_mm_s": 3.2532, "channel": "disc_y",
                         "band_hz": [10.0, 1000.0]},
            "overall": {"disc_y": {"velocity_rms_mm_s": 3.2532, "displacement_pp_um": 11.74,
                                   "acceleration_rms_m_s2": 3.04, "acceleration_peak_m_s2": 5.8,
                                   "crest_factor": 1.91, "kurtosis": 1.62}}}
    values = dict(status_from_diagnosis(diag).values)
    assert values["velocity RMS 10-1000 Hz (mm/s)"] == "3.253"
    assert values["ISO 20816 zone"].startswith("C (group2, rigid foundation; worst channel disc_y")
    assert values["displacement p-p (um)"] == "11.74" and values["kurtosis (-)"] == "1.62"
    assert "ISO 20816 zone" not in dict(status_from_diagnosis({**BASE, "faults": []}).values)
    assert "shaft displacement zone (ISO 7919-3)" not in values
    diag["iso20816"]["shaft_displacement"] = {"zone": "A", "displacement_pp_um": 11.74,
                                              "channel": "disc_y", "speed_rpm": 1000.0}
    values = dict(status_from_diagnosis(diag).values)
    assert (values["shaft displacement zone (ISO 7919-3)"]
            == "A (11.7 um p-p on disc_y at 1000 rpm)")
