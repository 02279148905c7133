"""rotorcm.apps.report.units: SI samples shown in the units engineers read."""

from __future__ import annotations

import pytest

from rotorcm.apps.report.units import DisplayUnit, derivative_unit, display_unit


@pytest.mark.parametrize(("unit", "factor", "label"), [
    ("m", 1e6, "µm"), ("m/s", 1e3, "mm/s"), ("m/s^2", 1.0, "m/s²"), ("m/s2", 1.0, "m/s²"),
    ("N", 1.0, "N"), ("g", 1.0, "g"), ("Pa", 1.0, "Pa"), ("", 1.0, "–")])
def test_display_units(unit, factor, label):
    assert display_unit(unit) == DisplayUnit(factor, label)


def test_a_displacement_of_12_um_reads_12():
    d = display_unit("m")
    assert 12e-6 * d.factor == pytest.approx(12.0)


def test_derivative_units_follow_the_chain():
    assert [derivative_unit(u) for u in ("m", "m/s", "m/s^2", "N", "g", "Pa")] == [
        "m/s", "m/s^2", "m/s^3", "N/s", "g/s", "Pa/s"]
