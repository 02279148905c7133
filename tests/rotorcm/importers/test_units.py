"""Unit labels to SI (rotorcm.importers.units)."""

from __future__ import annotations

import pytest

from rotorcm.errors import ParameterError
from rotorcm.importers.units import normalise_unit, unit_conversion
from rotorcm.signals import Quantity


@pytest.mark.parametrize(("label", "quantity", "factor"), [
    ("g", Quantity.ACCELERATION, 9.80665), ("m/s²", Quantity.ACCELERATION, 1.0),
    ("m/s/s", Quantity.ACCELERATION, 1.0), ("M/S**2", Quantity.ACCELERATION, 1.0),
    ("mg", Quantity.ACCELERATION, 9.80665e-3), ("mm/s", Quantity.VELOCITY, 1e-3),
    ("in/s", Quantity.VELOCITY, 0.0254), ("µm", Quantity.DISPLACEMENT, 1e-6),
    ("μm", Quantity.DISPLACEMENT, 1e-6), ("um", Quantity.DISPLACEMENT, 1e-6),
    ("mil", Quantity.DISPLACEMENT, 25.4e-6), ("N", Quantity.FORCE, 1.0),
    ("lbf", Quantity.FORCE, 4.4482216152605),
])
def test_factors_to_si(label, quantity, factor):
    c = unit_conversion(label)
    assert c.quantity is quantity and c.factor == pytest.approx(factor, rel=1e-15)


def test_normalised_spellings_and_conversion_text():
    assert normalise_unit(" m/s2 ") == "m/s^2" and normalise_unit("mm/sec") == "mm/s"
    assert unit_conversion("g").text == "g * 9.80665 -> m/s^2"
    assert unit_conversion("m").text == "none (m)"


def test_unknown_unit_and_wrong_quantity_name_the_parameter():
    with pytest.raises(ParameterError, match=r"unit='furlong'.*mm/s"):
        unit_conversion("furlong")
    with pytest.raises(ParameterError, match=r"a unit of velocity.*g measures acceleration"):
        unit_conversion("g", Quantity.VELOCITY)
    assert unit_conversion("um", Quantity.DISPLACEMENT).factor == 1e-6
