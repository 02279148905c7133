"""UFF type-58 reader (rotorcm.importers.uff), files written with pyuff."""

from __future__ import annotations

import numpy as np
import pytest
import pyuff

from rotorcm.errors import SignalError
from rotorcm.importers.uff import read_uff
from rotorcm.signals import Quantity


def _set(data, *, func_type=1, data_type=8, unit="um", even=True, fs=2560.0, name="probe"):
    t = np.arange(data.size) / fs
    return pyuff.prepare_58(func_type=func_type, rsp_node=7, rsp_dir=2, ref_node=0, ref_dir=0,
                            data=data, x=t, abscissa_spacing=1 if even else 0, id1=name,
                            ordinate_spec_data_type=data_type, ordinate_axis_units_lab=unit,
                            abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
                            orddenom_spec_data_type=0, z_axis_spec_data_type=0)


def test_quantity_unit_and_uneven_abscissa_rate(tmp_path):
    """Data type 8 is displacement; an abscissa given as values (spacing 0) gives the rate."""
    x = np.sin(np.arange(512) / 9.0)
    p = tmp_path / "d.uff"
    pyuff.UFF(str(p)).write_sets([_set(x, even=False)], mode="overwrite")
    raw = read_uff(p)
    assert raw.quantity is Quantity.DISPLACEMENT and raw.unit == "um"
    assert raw.channel_names == ("probe",)
    assert raw.sample_rate_hz == pytest.approx(2560.0, rel=1e-5)
    np.testing.assert_allclose(raw.samples[0], x, rtol=1e-10, atol=1e-12)


def test_non_time_sets_are_skipped_and_counted_or_refused(tmp_path):
    x = np.cos(np.arange(256) / 5.0)
    p = tmp_path / "mixed.uff"
    pyuff.UFF(str(p)).write_sets([_set(x), _set(x, func_type=4, name="frf")], mode="overwrite")
    raw = read_uff(p)
    assert raw.samples.shape == (1, 256) and raw.metadata["skipped_datasets"] == 1
    q = tmp_path / "frf.uff"
    pyuff.UFF(str(q)).write_sets([_set(x, func_type=4)], mode="overwrite")
    with pytest.raises(SignalError, match="no type-58 time record"):
        read_uff(q)


def test_duplicate_names_fall_back_to_node_and_direction(tmp_path):
    x = np.ones(64)
    p = tmp_path / "dup.uff"
    pyuff.UFF(str(p)).write_sets([_set(x), _set(2 * x)], mode="overwrite")
    assert read_uff(p).channel_names == ("7+Y#0", "7+Y#1")
