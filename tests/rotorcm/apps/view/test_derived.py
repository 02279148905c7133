"""Plot-ready records of rotorcm view: decimation, XY spectra with line stems, section, text."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.apps.view.derived import (
    SampleDecimator,
    defect_lines,
    poincare_record,
    report_record,
    spectrum_record,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError
from rotorcm.messages import make_fault_report, make_poincare, make_spectrum
from rotorcm.signals import Quantity, VibrationBlock


def _block(samples: np.ndarray, first: int, fs: float = 2000.0, t0_ns: int = 10**18):
    stamp = t0_ns + int(round(first * 1e9 / fs))
    return VibrationBlock(stamp_ns=stamp, frame_id="disc", quantity=Quantity.DISPLACEMENT,
                          unit="m", sample_rate_hz=fs, first_sample_index=first,
                          channel_names=("disc_x", "disc_y"), samples=samples)


def test_decimation_is_block_mean_and_carries_the_tail_across_blocks():
    """fs 2000 Hz to <= 300 Hz: k = 7; 3 blocks of 100 samples give 300 // 7 = 42 records,
    each the mean of 7 consecutive samples, stamped at their centre, whatever the block cuts."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=(2, 300))
    dec = SampleDecimator(max_rate_hz=300.0)
    assert dec.factor(2000.0) == 7
    out = []
    for i in range(3):
        out += dec.push(_block(x[:, 100 * i:100 * (i + 1)], 100 * i))
    assert len(out) == 300 // 7
    want = x[:, :294].reshape(2, 42, 7).mean(axis=2)
    np.testing.assert_allclose([r["disc_x"] for _, r in out], want[0], rtol=1e-12)
    np.testing.assert_allclose([r["disc_y"] for _, r in out], want[1], rtol=1e-12)
    stamps = np.array([t for t, _ in out])
    np.testing.assert_allclose(stamps - 10**18, (np.arange(42) * 7 + 3) * 0.5e6, atol=1)


def test_decimation_restarts_after_a_gap_and_keeps_nan_as_null():
    """A block that does not continue the stream drops the leftover; NaN becomes None."""
    dec = SampleDecimator(max_rate_hz=1000.0)  # k = 2
    first = dec.push(_block(np.ones((2, 5)), 0))
    assert len(first) == 2  # one sample left over
    x = np.ones((2, 4))
    x[0, 0] = np.nan
    after_gap = dec.push(_block(x, 50))
    assert len(after_gap) == 2  # the leftover of the first block was not used
    assert after_gap[0][1]["disc_x"] is None and after_gap[1][1]["disc_x"] == 1.0
    assert after_gap[0][0] == 10**18 + int(50.5 * 0.5e6)


def test_bad_rate_rejected():
    with pytest.raises(ParameterError, match="max_rate_hz"):
        SampleDecimator(max_rate_hz=0.0)


def test_lines_are_the_bearing_kinematics():
    """1X, VC, BPFO, BPFI of the preset at the shaft speed; unknown preset: 1X only."""
    f = load_preset("jis6306").frequencies(25.0)
    lines = defect_lines("jis6306", 25.0)
    assert lines == {"shaft_1x": 25.0, "vc": f.vc_hz, "bpfo": f.bpfo_hz, "bpfi": f.bpfi_hz}
    assert defect_lines("my_custom_bearing", 25.0) == {"shaft_1x": 25.0}
    assert defect_lines("jis6306", float("nan")) == {}


def _spectrum(amps: np.ndarray, df: float = 0.5):
    return make_spectrum(stamp_ns=10**18, frame_id="disc", kind=0, f0=0.0, df=df,
                         amplitudes=amps, channel_names=("disc_x", "disc_y"),
                         window="hann", averages=3, amplitude_unit="m")


def test_spectrum_xy_axis_channels_and_stems():
    """x = f0 + k df; one array per channel (channel-major unpacked); each line a stem at the
    nearest bin with the spectrum's maximum; a line beyond the axis is all zeros."""
    amps = np.zeros((2, 400))
    amps[0, 50] = 3.0
    amps[1, 90] = 5.0
    rec = spectrum_record(_spectrum(amps), {"shaft_1x": 25.1, "bpfi": 1e4})
    assert rec["frequency_hz"][:3] == [0.0, 0.5, 1.0] and len(rec["frequency_hz"]) == 400
    assert rec["amplitude"]["disc_x"][50] == 3.0 and rec["amplitude"]["disc_y"][90] == 5.0
    assert rec["max_over_channels"][50] == 3.0 and rec["max_over_channels"][90] == 5.0
    stem = np.array(rec["lines"]["shaft_1x"])
    assert stem[50] == 5.0 and np.count_nonzero(stem) == 1
    assert not any(rec["lines"]["bpfi"]) and rec["line_frequencies_hz"] == {"shaft_1x": 25.1}
    assert rec["kind"] == "amplitude" and rec["amplitude_unit"] == "m"
    cropped = spectrum_record(_spectrum(amps), max_frequency_hz=30.0)
    assert cropped["frequency_hz"][-1] == 30.0 and len(cropped["amplitude"]["disc_x"]) == 61


def test_poincare_scatter_unpacks_point_major():
    pts = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, np.nan]])
    msg = make_poincare(stamp_ns=10**18, frame_id="disc", section=0, period_s=0.04,
                        points=pts, coordinate_names=("disc_x", "disc_y"), unit="m",
                        motion_type="period-1")
    rec = poincare_record(msg)
    assert rec["x"] == [1.0, 3.0, 5.0] and rec["y"] == [2.0, 4.0, None]
    assert (rec["x_name"], rec["y_name"], rec["motion_type"]) == ("disc_x", "disc_y", "period-1")


def test_report_text_names_the_faults_or_healthy():
    faults = [{"type": "unbalance", "confidence": 0.9, "severity": 0.4, "evidence": "1X"}]
    kw = dict(stamp_ns=10**18, frame_id="disc", machine_id="m1", bearing="jis6306",
              window_s=4.0, shaft_hz=25.0, vc_hz=76.0, motion_type="period-1", peaks=[])
    rec = report_record(make_fault_report(faults=faults, **kw))
    assert rec["top_fault"] == "unbalance"
    assert rec["text"].startswith("m1: unbalance (confidence 0.90, severity 0.40)")
    assert "VC 76.00 Hz" in rec["text"]
    assert report_record(make_fault_report(faults=[], **kw))["text"].startswith("m1: healthy")
