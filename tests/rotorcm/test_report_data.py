"""Bag loading for reports: concatenation, gaps reported, bad metadata, no vibration."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.apps.report.data import SIM_PARAMS_KEY, bearing_overrides, load_bag
from rotorcm.bag.writer import BagWriter
from rotorcm.errors import BagError
from rotorcm.messages import VIBRATION_TYPE, encode_block
from rotorcm.signals import Quantity, VibrationBlock


def _block(first: int, n: int = 100, fs: float = 1000.0) -> VibrationBlock:
    x = np.arange(first, first + n, dtype=np.float64)[None, :]
    return VibrationBlock(stamp_ns=10**9 + round(first * 1e9 / fs), frame_id="f",
                          quantity=Quantity.DISPLACEMENT, unit="m", sample_rate_hz=fs,
                          first_sample_index=first, channel_names=("a",), samples=x)


def _bag(path, firsts, custom=None):
    with BagWriter(path, custom_data=custom or {}) as w:
        w.add_topic("/v", VIBRATION_TYPE)
        for f in firsts:
            b = _block(f)
            w.write("/v", b.stamp_ns, encode_block(b))
    return path


def test_contiguous_blocks_concatenate_in_order(tmp_path):
    """Blocks 0, 100, 200 give one record 0…299 (samples are their own index)."""
    d = load_bag(_bag(tmp_path / "b", [0, 100, 200]))
    rec = d.records[Quantity.DISPLACEMENT]
    np.testing.assert_array_equal(rec.block.samples[0], np.arange(300.0))
    assert d.notes == []


def test_gap_keeps_longest_run_and_says_so(tmp_path):
    """A gap (0, 100, then 300, 400, 500): the run 300…599 is kept, the loss is noted."""
    d = load_bag(_bag(tmp_path / "b", [0, 100, 300, 400, 500]))
    rec = d.records[Quantity.DISPLACEMENT]
    assert rec.block.first_sample_index == 300 and rec.block.n_samples == 300
    assert any("longest of 2 contiguous runs" in n for n in d.notes)


def test_bad_metadata_json_is_noted_not_fatal(tmp_path):
    """custom_data that is not JSON is reported in the notes and ignored."""
    d = load_bag(_bag(tmp_path / "b", [0], custom={SIM_PARAMS_KEY: "{oops"}))
    assert d.sim_params is None
    assert any(SIM_PARAMS_KEY in n for n in d.notes)


def test_bag_without_vibration_is_an_error(tmp_path):
    """A bag with no VibrationChunk message raises BagError naming the topics."""
    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/chatter", "std_msgs/msg/String")
    with pytest.raises(BagError, match="no decodable"):
        load_bag(tmp_path / "b")


def test_bearing_overrides_picks_geometry_keys():
    """Only BearingGeometry fields are taken from flat simulation parameters."""
    flat = {"n_balls": 9, "radial_gap_m": 1e-5, "shaft_speed_hz": 10.0, "preset": "jis6306"}
    assert bearing_overrides(flat) == {"n_balls": 9, "radial_gap_m": 1e-5}
