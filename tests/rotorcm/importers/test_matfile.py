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


def test_v73_without_h5py_is_not_available(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "h5py", None)  # import h5py raises ImportError
    p = tmp_path / "v.mat"
    p.write_bytes(b"MATLAB 7.3 MAT-file".ljust(128) + b"\x89HDF")
    with pytest.raises(NotAvailableError, match=r"v7\.3.*needs h5py.*-v7"):
        read_mat(p, variable="x")


def _write_v73(path, x, fs):
    """A v7.3 file as MATLAB lays it out: 512-byte user block with the MAT header, datasets
    stored transposed, MATLAB_class attributes, a struct as a group."""
    h5py = pytest.importorskip("h5py")
    with h5py.File(path, "w", userblock_size=512) as f:
        g = f.create_group("bearing")
        g.attrs["MATLAB_class"] = np.bytes_("struct")
        for name, value in (("gs", x[np.newaxis, :]), ("sr", np.array([[fs]]))):
            d = g.create_dataset(name, data=value)  # MATLAB n x 1 is HDF5 1 x n
            d.attrs["MATLAB_class"] = np.bytes_("double")
        m = f.create_dataset("both", data=np.vstack([x, 2 * x]))  # MATLAB n x 2
        m.attrs["MATLAB_class"] = np.bytes_("double")
        c = f.create_dataset("label", data=np.array([[ord(ch)] for ch in "rig"], np.uint16))
        c.attrs["MATLAB_class"] = np.bytes_("char")
    head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".ljust(116)
    with open(path, "r+b") as fh:
        fh.write(head + bytes(8) + b"\x00\x02IM")


def test_v73_struct_field_read_with_h5py(tmp_path):
    x = np.sin(np.arange(300) / 7.0)
    p = tmp_path / "v73.mat"
    _write_v73(p, x, 48828.0)
    raw = read_mat(p, variable="bearing.gs")
    assert raw.sample_rate_hz == 48828.0 and raw.metadata["mat_version"].startswith("7.3")
    np.testing.assert_array_equal(raw.samples[0], x)
    both = read_mat(p, variable="both")
    assert both.metadata["layout"] == "300 x 2: one channel per column"
    np.testing.assert_array_equal(both.samples[1], 2 * x)
    with pytest.raises(SignalError, match="is a str"):
        read_mat(p, variable="label")
    (tmp_path / "cut.mat").write_bytes(p.read_bytes()[:1500])
    with pytest.raises(SignalError, match=r"v7\.3"):
        read_mat(tmp_path / "cut.mat", variable="bearing.gs")
