"""Raw reader output to SI core records (rotorcm.importers.record)."""

from __future__ import annotations

import numpy as np
import pytest

from rotorcm.errors import ParameterError, SignalError
from rotorcm.importers.record import ImportOptions, RawRecord, finish, stack_channels
from rotorcm.signals import Quantity


def _raw(samples=None, **kw):
    x = np.arange(12.0).reshape(2, 6) if samples is None else samples
    args = {"channel_names": ("a", "b"), "sample_rate_hz": 100.0, "unit": None,
            "metadata": {"format": "test"}} | kw
    return RawRecord(samples=x, **args)


def test_scale_unit_rpm_and_channel_order():
    rec = finish(_raw(), ImportOptions(unit="mm/s", scale=2.0, rpm=1200, channels=("b", "a")),
                 where="t")
    b = rec.block
    assert b.channel_names == ("b", "a") and b.quantity is Quantity.VELOCITY
    np.testing.assert_allclose(b.samples, np.arange(12.0).reshape(2, 6)[::-1] * 2e-3)
    assert rec.rpm == pytest.approx(1200) and rec.shaft.interval_s == pytest.approx(0.06)
    assert rec.metadata["conversion"] == "* 2 (--scale) then mm/s * 0.001 -> m/s"
    assert rec.metadata["rpm_source"] == "given (--rpm)"


def test_file_unit_and_quantity_are_used_and_checked():
    rec = finish(_raw(unit="um", quantity=Quantity.DISPLACEMENT), ImportOptions(), where="t")
    assert rec.block.quantity is Quantity.DISPLACEMENT and rec.shaft is None
    with pytest.raises(ParameterError, match="a unit of velocity"):
        finish(_raw(unit="um"), ImportOptions(quantity=Quantity.VELOCITY), where="t")


def test_refusals():
    bad = np.arange(12.0).reshape(2, 6)
    bad[1, 4] = np.nan
    with pytest.raises(SignalError, match=r"channel b holds NaN/inf samples .*sample 4"):
        finish(_raw(bad), ImportOptions(unit="g"), where="t")
    with pytest.raises(SignalError, match="does not state the unit"):
        finish(_raw(), ImportOptions(), where="t")
    with pytest.raises(SignalError, match="does not state the sample rate"):
        finish(_raw(sample_rate_hz=None), ImportOptions(unit="g"), where="t")
    with pytest.raises(SignalError, match="no channel c; it holds a, b"):
        finish(_raw(), ImportOptions(unit="g", channels=("c",)), where="t")
    with pytest.raises(SignalError, match=r"differ in length \(x 3, y 2 samples\)"):
        stack_channels([np.ones(3), np.ones(2)], ["x", "y"], "t")


@pytest.mark.parametrize(("kw", "name"), [({"rpm": -1.0}, "rpm"), ({"scale": 0.0}, "scale"),
                                          ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
                                          ({"channels": ("a", "a")}, "channels"),
                                          ({"unit": "parsec"}, "unit")])
def test_options_validated_on_construction(kw, name):
    with pytest.raises(ParameterError, match=f"invalid parameter {name}="):
        ImportOptions(**kw)
