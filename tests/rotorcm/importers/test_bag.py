"""rotorcm.importers.bag + fault_analyzer_node.offline: record → bag → record round trip."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from fault_analyzer_node.offline import read_bag_record
from rotorcm.bag.keys import IMPORT_KEY
from rotorcm.errors import BagError
from rotorcm.importers.bag import write_record_bag
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock


def _record(n=12345, fs=1000.0):
    x = np.random.default_rng(0).standard_normal((2, n))
    block = VibrationBlock(stamp_ns=5_000_000_000, frame_id="s", quantity=Quantity.ACCELERATION,
                           unit="m/s^2", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("a", "b"), samples=x)
    kp = 5_000_000_000 + np.arange(0, int(n / fs * 20)) * 50_000_000
    shaft = ShaftReference(stamp_ns=block.stamp_ns, frame_id="shaft", keyphasor_ns=kp,
                           first_revolution_index=0, shaft_speed_hz=20.0, shaft_angle_rad=0.0,
                           interval_s=n / fs)
    return block, shaft


def test_round_trip_samples_keyphasor_and_metadata(tmp_path):
    block, shaft = _record()
    n = write_record_bag(tmp_path / "b", block, shaft, {"bearing": "skf6205", "rpm": 1200},
                         namespace="/m1", block_s=0.25)
    assert n == 50
    rec = read_bag_record(tmp_path / "b")
    assert rec.topic == "/m1/vibration/acceleration"
    assert_array_equal(rec.block.samples, block.samples)
    assert rec.block.stamp_ns == block.stamp_ns and rec.block.channel_names == ("a", "b")
    assert_array_equal(rec.shaft.keyphasor_ns, shaft.keyphasor_ns)
    assert rec.shaft.shaft_speed_hz == 20.0
    assert rec.custom_data[IMPORT_KEY] == {"bearing": "skf6205", "rpm": 1200}
    assert rec.notes == []


def test_errors(tmp_path):
    block, shaft = _record(n=100)
    write_record_bag(tmp_path / "b", block, shaft, {})
    with pytest.raises(BagError, match="exists"):
        write_record_bag(tmp_path / "b", block, shaft, {})
    with pytest.raises(BagError, match="no vibration topic"):
        read_bag_record(tmp_path / "b", topic="/nope")
    with pytest.raises(BagError, match="not found"):
        read_bag_record(tmp_path / "missing")
