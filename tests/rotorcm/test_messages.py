"""Round trips of core records through CDR, and agreement with rclpy's serializer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from rotorcm.errors import SignalError
from rotorcm.messages import (
    decode_block,
    decode_shaft,
    encode_block,
    encode_shaft,
    make_fault_report,
    time_to_ns,
)
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.typestore import serialize


def _block(n_ch=3, n=1000, seed=0, index=123):
    rng = np.random.default_rng(seed)
    return VibrationBlock(
        stamp_ns=1_700_000_000_987_654_321, frame_id="disc", quantity=Quantity.VELOCITY,
        unit="m/s", sample_rate_hz=20_000.0, first_sample_index=index,
        channel_names=tuple(f"c{i}" for i in range(n_ch)), samples=rng.normal(size=(n_ch, n)))


@pytest.mark.parametrize("quantity", list(Quantity))
def test_block_roundtrip(quantity):
    """Every field survives encode -> decode exactly (bit-equal samples)."""
    b = _block()
    b = VibrationBlock(b.stamp_ns, b.frame_id, quantity, quantity.si_unit, b.sample_rate_hz,
                       b.first_sample_index, b.channel_names, b.samples)
    out = decode_block(encode_block(b))
    assert (out.stamp_ns, out.frame_id, out.quantity, out.unit, out.sample_rate_hz,
            out.first_sample_index, out.channel_names) == (
        b.stamp_ns, b.frame_id, quantity, quantity.si_unit, b.sample_rate_hz,
        b.first_sample_index, b.channel_names)
    np.testing.assert_array_equal(out.samples, b.samples)


def test_block_bytes_readable_by_rclpy():
    """rclpy deserializes our CDR; re-serialized by rclpy it decodes to the same block."""
    from rotorcm_msgs.msg import VibrationChunk

    b = _block()
    msg = deserialize_message(encode_block(b), VibrationChunk)
    assert msg.first_sample_index == 123 and msg.samples_per_channel == 1000
    assert msg.samples[1000] == b.samples[1, 0]
    back = decode_block(serialize_message(msg))
    np.testing.assert_array_equal(back.samples, b.samples)


def test_shaft_roundtrip():
    """Keyphasor instants (ns) and scalars survive a round trip."""
    ref = ShaftReference(stamp_ns=5_000_000_000, frame_id="shaft",
                         keyphasor_ns=np.array([5_010_000_000, 5_070_000_001]),
                         first_revolution_index=42, shaft_speed_hz=16.6667,
                         shaft_angle_rad=1.25, interval_s=0.1)
    out = decode_shaft(encode_shaft(ref))
    np.testing.assert_array_equal(out.keyphasor_ns, ref.keyphasor_ns)
    assert (out.first_revolution_index, out.shaft_speed_hz, out.shaft_angle_rad,
            out.interval_s) == (42, 16.6667, 1.25, 0.1)


def test_inconsistent_sample_count_rejected():
    """A chunk whose samples do not fill channels x samples_per_channel is an error."""
    from rotorcm.messages import VIBRATION_TYPE, _cls, header

    msg = _cls(VIBRATION_TYPE)(header=header(0, "x"), quantity=0, unit="m",
                               sample_rate_hz=1.0, first_sample_index=0,
                               samples_per_channel=10, channel_names=["a", "b"],
                               samples=np.zeros(15))
    with pytest.raises(SignalError, match="expected 2 channels x 10 = 20"):
        decode_block(serialize(msg, VIBRATION_TYPE))


def test_garbage_payload_rejected():
    """Random bytes give a SignalError, not an arbitrary exception."""
    with pytest.raises(SignalError, match="malformed VibrationChunk"):
        decode_block(b"\x00\x01\x00\x00garbage")


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"samples": np.zeros((2, 5))}, "shape"),
    ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
    ({"sample_rate_hz": float("nan")}, "sample_rate_hz"),
    ({"first_sample_index": -1}, "first_sample_index"),
])
def test_block_validation(kwargs, match):
    """Invalid blocks are rejected with the offending field named."""
    base = {"stamp_ns": 0, "frame_id": "f", "quantity": Quantity.DISPLACEMENT, "unit": "m",
            "sample_rate_hz": 10.0, "first_sample_index": 0, "channel_names": ("a", "b", "c"),
            "samples": np.zeros((3, 5))}
    base.update(kwargs)
    with pytest.raises(SignalError, match=match):
        VibrationBlock(**base)


def test_fault_report_builder():
    """JSON-contract dicts map onto FaultReport fields."""
    from rotorcm.messages import FAULT_REPORT_TYPE

    msg = make_fault_report(
        stamp_ns=2_500_000_000, frame_id="disc", machine_id="m1", bearing="jis6306",
        window_s=2.0, shaft_hz=16.67, vc_hz=51.41, motion_type="period-1",
        faults=[{"type": "unbalance", "confidence": 0.9, "severity": 0.4, "evidence": "1X"}],
        peaks=[{"freq_hz": 16.67, "amplitude": 1e-6, "label": "1X"}])
    assert time_to_ns(msg.header.stamp) == 2_500_000_000
    assert msg.hypotheses[0].fault_type == "unbalance" and msg.peaks[0].label == "1X"
    assert len(serialize(msg, FAULT_REPORT_TYPE)) > 0


def test_fault_report_carries_the_fitted_size_with_units():
    """A fitted fault's size (``analyze --fit``'s ``size`` and ``misfit``) reaches the
    FaultHypothesis fields and survives CDR; an unfitted one has NaN and an empty parameter."""
    from rotorcm.messages import FAULT_REPORT_TYPE
    from rotorcm.typestore import deserialize

    fitted = {"type": "inner_race_waviness", "confidence": 0.9, "severity": 0.5,
              "evidence": "4VC-9X", "misfit": 0.8,
              "size": {"parameter": "inner_waviness_pmax_m", "value": 1.4e-6, "low": 1.2e-6,
                       "high": 1.6e-6, "unit": "m"}}
    bare = {"type": "unbalance", "confidence": 0.5, "severity": 0.2, "evidence": "1X",
            "size_note": "no machine model"}
    msg = make_fault_report(stamp_ns=1, frame_id="disc", machine_id="m1", bearing="jis6306",
                            window_s=2.0, shaft_hz=16.67, vc_hz=51.41, motion_type="",
                            faults=[fitted, bare], peaks=[])
    back = deserialize(serialize(msg, FAULT_REPORT_TYPE), FAULT_REPORT_TYPE)
    h0, h1 = back.hypotheses
    assert (h0.size_parameter, h0.size_unit) == ("inner_waviness_pmax_m", "m")
    assert (h0.size_low, h0.size_value, h0.size_high, h0.misfit) == pytest.approx(
        (1.2e-6, 1.4e-6, 1.6e-6, 0.8))
    assert h1.size_parameter == "" and math.isnan(h1.size_value) and math.isnan(h1.misfit)
    assert h1.size_note == "no machine model"


@pytest.mark.parametrize(("names", "per_channel", "match"), [
    ([], 500, "holds no data: 0 channels x 500"),
    (["a"], 0, "holds no data: 1 channels x 0"),
    (["a", "a"], 3, "repeats channel names"),
])
def test_empty_or_ambiguous_chunks_rejected(names, per_channel, match):
    """Zero-channel chunks (samples_per_channel 500, no samples) decoded to a (0, 500) block
    that killed the analyzer's worker thread (issue 17); no-sample and repeated-name chunks
    are rejected too."""
    from rotorcm.messages import VIBRATION_TYPE, _cls, header

    msg = _cls(VIBRATION_TYPE)(header=header(0, "x"), quantity=0, unit="m",
                               sample_rate_hz=1000.0, first_sample_index=0,
                               samples_per_channel=per_channel, channel_names=names,
                               samples=np.zeros(len(names) * per_channel))
    with pytest.raises(SignalError, match=match):
        decode_block(serialize(msg, VIBRATION_TYPE))


@pytest.mark.parametrize("rate", [1e-300, 0.0, -5.0, float("nan"), float("inf"), 1e12])
def test_implausible_sample_rate_rejected(rate):
    """1e-300 Hz decoded and overflowed the window arithmetic (found by the property test)."""
    from rotorcm.messages import VIBRATION_TYPE, _cls, header

    msg = _cls(VIBRATION_TYPE)(header=header(0, "x"), quantity=0, unit="m",
                               sample_rate_hz=rate, first_sample_index=0,
                               samples_per_channel=2, channel_names=["a"], samples=np.zeros(2))
    with pytest.raises(SignalError, match="sample_rate_hz"):
        decode_block(serialize(msg, VIBRATION_TYPE))


def test_fault_report_carries_the_overall_levels():
    """Issue 19: ``overall``/``iso20816`` map onto the appended fields in SI units; rclpy
    reads the rosbags bytes (the installed interface has the fields); without levels the
    fields are NaN and the zone empty."""
    import math

    from rotorcm_msgs.msg import FaultReport

    from rotorcm.messages import FAULT_REPORT_TYPE

    base = dict(stamp_ns=1, frame_id="disc", machine_id="m1", bearing="jis6306", window_s=2.0,
                shaft_hz=16.67, vc_hz=51.41, motion_type="", faults=[], peaks=[])
    overall = {"disc_x": {"velocity_rms_mm_s": 3.25, "displacement_pp_um": 11.7,
                          "acceleration_rms_m_s2": 3.0, "acceleration_peak_m_s2": 5.8,
                          "crest_factor": 1.9, "kurtosis": 1.6},
               "acc": {"velocity_rms_mm_s": 1.0, "displacement_pp_um": None,
                       "acceleration_rms_m_s2": 2.0, "acceleration_peak_m_s2": 9.0,
                       "crest_factor": 4.5, "kurtosis": None}}
    iso = {"zone": "C", "machine_group": "group2", "foundation": "rigid",
           "velocity_rms_mm_s": 3.25, "channel": "disc_x", "band_hz": [10.0, 1000.0],
           "shaft_displacement": {"zone": "A", "displacement_pp_um": 11.7}}
    raw = serialize(make_fault_report(**base, overall=overall, iso20816=iso), FAULT_REPORT_TYPE)
    msg = deserialize_message(raw, FaultReport)
    assert (msg.iso20816_zone, msg.iso20816_channel) == ("C", "disc_x")
    assert msg.shaft_displacement_zone == "A"
    assert msg.velocity_rms_m_s == pytest.approx(3.25e-3)
    assert (msg.velocity_band_low_hz, msg.velocity_band_high_hz) == (10.0, 1000.0)
    assert list(msg.level_channels) == ["disc_x", "acc"]
    assert msg.channel_displacement_pp_m[0] == pytest.approx(11.7e-6)
    assert math.isnan(msg.channel_displacement_pp_m[1]) and math.isnan(msg.channel_kurtosis[1])
    assert list(msg.channel_acceleration_peak_m_s2) == pytest.approx([5.8, 9.0])
    empty = deserialize_message(serialize(make_fault_report(**base), FAULT_REPORT_TYPE),
                                FaultReport)
    assert empty.iso20816_zone == "" and math.isnan(empty.velocity_rms_m_s)
    assert empty.shaft_displacement_zone == ""
    assert list(empty.level_channels) == []
