"""One palette: every line family and fault type has a colour, families are distinct."""

from __future__ import annotations

from fault_analyzer_node.classify import FaultType
from fault_analyzer_node.families import Family
from rotorcm.apps.report.palette import FAMILY_COLOURS, LineKind, family_colour, fault_colour
from rotorcm.apps.report.units import derivative_unit, display_unit


def test_every_family_has_its_own_colour():
    """Each analyzer Family maps to a LineKind colour; no two kinds share one."""
    assert {family_colour(f) for f in Family} == set(FAMILY_COLOURS.values())
    assert len(set(FAMILY_COLOURS.values())) == len(LineKind)


def test_fault_types_wear_their_family_colour():
    """Defects and waviness of a race share that race's colour; unknown types are grey."""
    for t in FaultType:
        assert fault_colour(t.value).startswith("#")
    assert fault_colour("inner_race_defect") == FAMILY_COLOURS[LineKind.BPFI]
    assert fault_colour("outer_race_defect") == FAMILY_COLOURS[LineKind.VC]
    assert fault_colour("ball_defect") == FAMILY_COLOURS[LineKind.BALL]
    assert fault_colour("no_such_type") == FAMILY_COLOURS[LineKind.SIDEBAND]


def test_display_units():
    """m → µm (×1e6), m/s → mm/s (×1e3), m/s^2 unchanged; unknown units pass through."""
    assert display_unit("m") == (1e6, "µm")
    assert display_unit("m/s") == (1e3, "mm/s")
    assert display_unit("m/s^2") == (1.0, "m/s²")
    assert display_unit("furlong") == (1.0, "furlong")
    assert derivative_unit("m") == "m/s" and derivative_unit("m/s") == "m/s^2"
