"""Tests of rotorcm.importers.cwru: channel by name from the file number, rate, rpm, units."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import savemat

from rotorcm.errors import ParameterError, SignalError
from rotorcm.importers.cwru import STANDARD_GRAVITY_M_S2, file_number, read_cwru
from rotorcm.paths import shared_dir
from rotorcm.signals import Quantity

CWRU = shared_dir() / "data" / "cwru"


def _fake(tmp_path, name, **variables):
    p = tmp_path / name
    savemat(p, variables)
    return p


def test_channel_chosen_by_number_not_first_match(tmp_path):
    """A file that also holds another record's DE copy (like CWRU 99.mat) reads its own."""
    p = _fake(tmp_path, "12k_Drive_End_X_099.mat", X098_DE_time=np.ones((10, 1)),
              X099_DE_time=2 * np.ones((10, 1)), X099RPM=np.array([[1772]], dtype=np.uint16),
              ans=np.zeros(1))
    rec = read_cwru(p, keep_g=True)
    assert rec.number == 99
    assert np.all(rec.block.samples == 2.0)
    assert rec.block.sample_rate_hz == 12000.0
    assert rec.rpm == 1772.0
    assert rec.shaft.shaft_speed_hz == pytest.approx(1772 / 60)


def test_conversion_to_si_and_metadata(tmp_path):
    p = _fake(tmp_path, "48k_7.mat", X007_FE_time=np.full((5, 1), 0.5),
              X007RPM=np.array([[1750]]))
    rec = read_cwru(p, channel="FE")
    assert rec.block.unit == "m/s^2" and rec.block.quantity is Quantity.ACCELERATION
    assert rec.block.samples[0, 0] == pytest.approx(0.5 * STANDARD_GRAVITY_M_S2)
    assert rec.block.sample_rate_hz == 48000.0
    assert rec.metadata["variable"] == "X007_FE_time"


def test_errors(tmp_path):
    p = _fake(tmp_path, "123.mat", X123_DE_time=np.ones((5, 1)))
    with pytest.raises(SignalError, match="sample rate"):
        read_cwru(p, rpm=1797)
    with pytest.raises(SignalError, match="no X123RPM"):
        read_cwru(p, sample_rate_hz=12000)
    with pytest.raises(SignalError, match="holds X123_DE_time"):
        read_cwru(p, channel="BA", rpm=1797, sample_rate_hz=12000)
    with pytest.raises(ParameterError, match="channel"):
        read_cwru(p, channel="XX")
    with pytest.raises(SignalError, match="number"):
        file_number("normal.mat")
    bad = tmp_path / "12k_1.mat"
    bad.write_bytes(b"not a mat file")
    with pytest.raises(SignalError, match="cannot read"):
        read_cwru(bad)
    with pytest.raises(SignalError, match="no such file"):
        read_cwru(tmp_path / "12k_2.mat")


@pytest.mark.skipif(not CWRU.is_dir(), reason="shared CWRU data not present")
def test_real_records_match_manifest():
    """Rates, lengths and rpm of two real records as listed in MANIFEST.md."""
    r97 = read_cwru(CWRU / "normal_0_97.mat")
    assert (r97.block.sample_rate_hz, r97.block.n_samples, r97.rpm) == (48000.0, 243938, 1796)
    r105 = read_cwru(CWRU / "12k_Drive_End_IR007_0_105.mat", keep_g=True)
    assert (r105.block.sample_rate_hz, r105.block.n_samples, r105.rpm) == (12000.0, 121265, 1797)
    assert r105.block.unit == "g"


@pytest.mark.parametrize(("data", "rpm", "match"), [
    ("abc", np.array([[1797]]), r"X105_DE_time holds a string \(char array\)"),
    (np.array([np.ones(2), "x"], dtype=object), np.array([[1797]]), "cell array or struct"),
    (np.ones((8, 1)) * (1 - 1j), np.array([[1797]]), "complex numbers"),
    (np.ones((8, 3)), np.array([[1797]]), r"shape \(8, 3\)"),
    (np.ones((8, 1)), "1797", "X105RPM holds a string"),
    (np.ones((8, 1)), np.array([[1797, 1750]]), "one finite shaft speed"),
    (np.ones((8, 1)), np.array([[-5.0]]), "one finite shaft speed"),
    (np.ones((8, 1)), np.array([[1797 + 1j]]), "X105RPM holds complex numbers"),
])
def test_non_real_data_or_rpm_is_refused(tmp_path, data, rpm, match):
    """Nothing but real numbers is imported: no silent cast, no dropped imaginary part."""
    p = _fake(tmp_path, "12k_105.mat", X105_DE_time=data, X105RPM=rpm)
    with pytest.raises(SignalError, match=match):
        read_cwru(p)


def test_integer_samples_and_row_vectors_are_read(tmp_path):
    p = _fake(tmp_path, "12k_105.mat", X105_DE_time=np.arange(6, dtype=np.int16)[None, :],
              X105RPM=np.array([[1797.0]]))
    rec = read_cwru(p, keep_g=True)
    assert rec.block.samples.tolist() == [[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]]
