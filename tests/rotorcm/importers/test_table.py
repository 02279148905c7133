"""CSV/delimited text reader (rotorcm.importers.table)."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.errors import SignalError
from rotorcm.importers.table import read_csv


@pytest.mark.parametrize("sep", [",", ";", "\t", " "])
def test_delimiters_without_header(tmp_path, sep):
    x = np.arange(20.0).reshape(10, 2) / 7
    p = tmp_path / "x.csv"
    p.write_text("# exported by a logger\n" + "\n".join(sep.join(repr(float(v)) for v in row)
                                                        for row in x))
    raw = read_csv(p)
    assert raw.channel_names == ("ch0", "ch1") and raw.sample_rate_hz is None
    np.testing.assert_array_equal(raw.samples, x.T)


def test_time_column_rules(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time,a\n0,1\n0.001,2\n0.003,3\n")
    with pytest.raises(SignalError, match="not evenly increasing"):
        read_csv(p)
    raw = read_csv(p, sample_rate_given=True)  # the user's rate: time is just a column
    assert raw.channel_names == ("time", "a")


def test_empty_and_header_only(tmp_path):
    (tmp_path / "e.csv").write_text("# nothing\n\n")
    with pytest.raises(SignalError, match="no data row"):
        read_csv(tmp_path / "e.csv")
    (tmp_path / "h.csv").write_text("a,b\n")
    with pytest.raises(SignalError, match="header but no data row"):
        read_csv(tmp_path / "h.csv")
