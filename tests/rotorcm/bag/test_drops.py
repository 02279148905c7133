"""Dropped-sample accounting from VibrationChunk first_sample_index continuity."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.bag.drops import DropCounter, chunk_index_fields
from rotorcm.bag.synthetic import vibration_stream
from rotorcm.messages import encode_block
from rotorcm.signals import Quantity, VibrationBlock


@pytest.mark.parametrize("frame_id", ["", "a", "abc", "abcd", "bearing_de"])
@pytest.mark.parametrize("unit", ["", "m", "m/s", "m/s^2"])
def test_header_parse_equals_full_decode(frame_id, unit):
    """The header-only CDR walk gives the same index/count for every string alignment."""
    block = VibrationBlock(stamp_ns=123, frame_id=frame_id, quantity=Quantity.VELOCITY,
                           unit=unit, sample_rate_hz=2.5e4, first_sample_index=2**40 + 7,
                           channel_names=("x", "y", "z"), samples=np.ones((3, 11)))
    assert chunk_index_fields(encode_block(block)) == (2**40 + 7, 11)


def test_gaps_counted_in_samples():
    """Two missing chunks of 100 samples → 200 dropped samples in 2 gaps."""
    raws = [v for _, v, _ in vibration_stream(10, samples_per_block=100)]
    dc = DropCounter()
    missing = [dc.feed("/v", r) for i, r in enumerate(raws) if i not in (3, 7)]
    assert sum(missing) == 200 == dc.dropped["/v"]
    assert dc.streams["/v"].gaps == 2 and dc.streams["/v"].chunks == 8
    assert "200 dropped in 2 gaps" in dc.report()[0]


def test_restart_is_not_a_drop_and_garbage_is_counted():
    """An index going backwards (looped replay) is a restart; garbage is 'undecodable'."""
    raws = [v for _, v, _ in vibration_stream(4, samples_per_block=10)]
    dc = DropCounter()
    for raw in raws + raws:
        dc.feed("/v", raw)
    s = dc.streams["/v"]
    assert (s.dropped_samples, s.restarts, s.chunks) == (0, 1, 8)
    assert dc.feed("/v", b"\x00\x01\x00\x00garbage") == 0
    assert dc.feed("/v", b"xx") == 0
    assert dc.streams["/v"].undecodable == 2
