"""Any MATLAB file (rotorcm.importers.matfile), files written with scipy.io.savemat."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import savemat

from rotorcm.errors import NotAvailableError, SignalError
from rotorcm.importers.matfile import read_mat


def test_nested_struct_field_and_rate_sibling(tmp_path):
    p = tmp_path / "n.mat"
    x = np.arange(50.0)
    savemat(p, {"rig": {"de": {"acc": x, "Fs": 25600}, "speed": 30}})
    raw = read_mat(p, variable="rig.de.acc")
    assert raw.sample_rate_hz == 25600.0 and raw.metadata["sample_rate_source"] == \
        "variable rig.de.Fs"
    np.testing.assert_array_equal(raw.samples[0], x)
    with pytest.raises(SignalError, match=r"rig.speed is not a struct"):
        read_mat(p, variable="rig.speed.x")


def test_rows_layout_and_refusals(tmp_path):
    p = tmp_path / "r.mat"
    savemat(p, {"two": np.vstack([np.ones(40), np.zeros(40)]), "z": np.ones(5) * 1j,
                "c": np.array(["ab", "cd"], dtype=object), "cube": np.ones((2, 3, 4))})
    raw = read_mat(p, variable="two")
    assert raw.samples.shape == (2, 40)
    assert raw.metadata["layout"] == "2 x 40: one channel per row"
    for var, match in (("z", "complex"), ("c", "cell array"), ("cube", "shape")):
        with pytest.raises(SignalError, match=match):
            read_mat(p, variable=var)
    with pytest.raises(SignalError, match="pass --variable NAME"):
        read_mat(p)  # two numeric candidates (two, cube)


def test_v73_is_not_available(tmp_path):
    p = tmp_path / "v.mat"
    p.write_bytes(b"MATLAB 7.3 MAT-file".ljust(128) + b"\x89HDF")
    with pytest.raises(NotAvailableError, match=r"v7\.3.*-v7"):
        read_mat(p, variable="x")
