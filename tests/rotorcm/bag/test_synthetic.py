"""rotorcm.bag.synthetic: the seeded two-tone stream and its bag (tests and benchmarks use it)."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.bag import BagReader
from rotorcm.bag.synthetic import SENSOR_OFFER, vibration_stream, write_synthetic_bag
from rotorcm.messages import decode_block, decode_shaft


def test_blocks_are_contiguous_and_the_keyphasor_marks_whole_turns():
    fs, n, f_s = 10_000.0, 256, 25.0
    items = list(vibration_stream(5, n_channels=3, samples_per_block=n, sample_rate_hz=fs,
                                  shaft_hz=f_s, start_ns=0))
    blocks = [decode_block(v) for _, v, _ in items]
    assert [b.first_sample_index for b in blocks] == [0, 256, 512, 768, 1024]
    assert [s for s, _, _ in items] == [round(k * n / fs * 1e9) for k in range(5)]
    assert blocks[0].channel_names == ("ch0", "ch1", "ch2") and blocks[0].unit == "m"
    x = np.hstack([b.samples for b in blocks])
    assert np.max(np.abs(x)) == pytest.approx(1.2e-5, rel=0.05)  # 1X 10 um + 3.3X 2 um
    marks = np.concatenate([decode_shaft(s).keyphasor_ns for _, _, s in items])
    np.testing.assert_array_equal(marks, np.round(np.arange(marks.size) / f_s * 1e9))
    assert marks.size == int(np.ceil(5 * n / fs * f_s))


def test_the_noise_is_seeded():
    a = [decode_block(v).samples for _, v, _ in vibration_stream(2, seed=3)]
    b = [decode_block(v).samples for _, v, _ in vibration_stream(2, seed=3)]
    c = [decode_block(v).samples for _, v, _ in vibration_stream(2, seed=4)]
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[1], c[1])


def test_the_bag_holds_what_was_written(tmp_path):
    written = write_synthetic_bag(tmp_path / "b", 6, namespace="/m1",
                                  custom_data={"note": "x"})
    with BagReader(tmp_path / "b") as r:
        got = [(m.topic, m.log_time_ns, bytes(m.raw)) for m in r.messages()]
        assert r.custom_data == {"note": "x"} and r.finished
        assert r.topics["/m1/vibration/displacement"].offered_qos == (SENSOR_OFFER,)
    assert sorted(got) == sorted(written) and len(written) == 12
