"""rotorcm.bag.info: the summary ``rotorcm info`` prints (sizes, stamps, topics, custom data)."""

from __future__ import annotations

import json

from rotorcm.bag import BagReader
from rotorcm.bag.info import describe, format_size, format_stamp
from rotorcm.bag.keys import SIM_PARAMS_KEY
from rotorcm.bag.synthetic import write_synthetic_bag


def test_sizes_use_binary_units():
    assert format_size(0) == "0 B" and format_size(1023) == "1023 B"
    assert format_size(1536) == "1.5 KiB" and format_size(5 * 2**20) == "5.0 MiB"
    assert format_size(3 * 2**40) == "3072.0 GiB"  # GiB is the largest unit


def test_stamps_show_utc_and_raw_seconds():
    assert format_stamp(1_500_000_000_250_000_000) == (
        "2017-07-14 02:40:00.250000000 UTC (1500000000.250000000 s)")
    assert format_stamp(7) == "1970-01-01 00:00:00.000000007 UTC (0.000000007 s)"


def test_summary_lists_topics_counts_and_pretty_custom_data(tmp_path):
    write_synthetic_bag(tmp_path / "b", 4, custom_data={
        SIM_PARAMS_KEY: json.dumps({"speed": {"shaft_speed_hz": 25.0}}), "note": "plain"})
    with BagReader(tmp_path / "b") as r:
        text = describe(r)
    lines = text.splitlines()
    assert "Status:            finished" in lines and "Messages:          8" in lines
    assert any(ln.startswith("  /rotor/vibration/displacement  rotorcm_msgs/msg/VibrationChunk"
                             "  count 4") for ln in lines)
    assert f"  {SIM_PARAMS_KEY}:" in lines and '        "shaft_speed_hz": 25.0' in lines
    assert "  note: plain" in lines
