"""Display units of report figures: SI samples scaled to the unit engineers read.

Displacements are shown in µm, velocities in mm/s, accelerations in m/s², forces in N;
anything else is shown as stored.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["DisplayUnit", "derivative_unit", "display_unit"]


class DisplayUnit(NamedTuple):
    """Factor from the stored unit to the shown one, and the shown unit's label."""

    factor: float
    label: str


_UNITS: dict[str, DisplayUnit] = {
    "m": DisplayUnit(1e6, "µm"),
    "m/s": DisplayUnit(1e3, "mm/s"),
    "m/s^2": DisplayUnit(1.0, "m/s²"),
    "m/s2": DisplayUnit(1.0, "m/s²"),
    "g": DisplayUnit(1.0, "g"),
    "N": DisplayUnit(1.0, "N"),
}

_DERIVATIVE = {"m": "m/s", "m/s": "m/s^2", "m/s^2": "m/s^3", "g": "g/s", "N": "N/s"}


def display_unit(unit: str) -> DisplayUnit:
    """Display scaling of a stored unit string (``m`` → µm, ``m/s`` → mm/s …)."""
    return _UNITS.get(unit, DisplayUnit(1.0, unit or "–"))


def derivative_unit(unit: str) -> str:
    """Stored unit of the time derivative (``m`` → ``m/s``)."""
    return _DERIVATIVE.get(unit, f"{unit}/s")
