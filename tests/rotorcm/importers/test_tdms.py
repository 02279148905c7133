"""TDMS reader (rotorcm.importers.tdms), files written with npTDMS."""

from __future__ import annotations

import numpy as np
import pytest
from nptdms import ChannelObject, TdmsWriter

from rotorcm.errors import SignalError
from rotorcm.importers.tdms import read_tdms


def _write(path, groups):
    with TdmsWriter(str(path)) as w:
        w.write_segment([ChannelObject(g, c, data, properties=props)
                         for g, chans in groups.items() for c, data, props in chans])


def test_group_choice_rate_unit_and_start_time(tmp_path):
    x = np.arange(100, dtype=np.float64)
    props = {"wf_increment": 1 / 51200, "unit_string": "g",
             "wf_start_time": np.datetime64("2026-12-01T08:00:00")}
    p = tmp_path / "two.tdms"
    _write(p, {"run1": [("ax", x, props)], "run2": [("ax", 2 * x, props), ("ay", x, props)]})
    with pytest.raises(SignalError, match=r"2 groups with numeric channels \(run1, run2\)"):
        read_tdms(p)
    raw = read_tdms(p, group="run2")
    assert raw.channel_names == ("ax", "ay") and raw.unit == "g"
    assert raw.sample_rate_hz == pytest.approx(51200.0)
    assert raw.stamp_ns == int(np.datetime64("2026-12-01T08:00:00", "ns").astype(np.int64))
    np.testing.assert_array_equal(raw.samples[0], 2 * x)


def test_no_increment_leaves_the_rate_to_the_user(tmp_path):
    p = tmp_path / "bare.tdms"
    _write(p, {"g": [("c", np.ones(10), {})]})
    raw = read_tdms(p)
    assert raw.sample_rate_hz is None and raw.unit is None


def test_units_that_differ_are_refused(tmp_path):
    p = tmp_path / "units.tdms"
    _write(p, {"g": [("a", np.ones(10), {"unit_string": "g"}),
                     ("b", np.ones(10), {"unit_string": "m/s^2"})]})
    with pytest.raises(SignalError, match="differ in unit_string"):
        read_tdms(p)
