"""ISO 20816-3 evaluation zones A/B/C/D of broad-band velocity r.m.s. (no ROS).

The zone boundaries are data: ``rotorcm/standards/iso20816_3.toml`` (ISO 20816-3:2022
Annex A, Tables A.1/A.2; the same velocity values as ISO 10816-3:2009 [1]_), selected by the
machine group and the foundation. Zones [1]_:

- A: newly commissioned machines;
- B: unrestricted long-term operation;
- C: unsatisfactory for long-term continuous operation (limited period only);
- D: severe enough to cause damage.

A level equal to a boundary belongs to the lower zone (the boundaries are upper limits).

References
----------
.. [1] ISO 20816-3:2022, Mechanical vibration - Measurement and evaluation of machine
   vibration - Part 3: Industrial machinery with a power rating above 15 kW and operating
   speeds between 120 r/min and 30 000 r/min, Annex A.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from enum import Enum
from functools import cache
from importlib import resources
from typing import Any

from rotorcm.errors import ParameterError
from rotorcm.validation import check_range

__all__ = ["Foundation", "MachineGroup", "ShaftLimits", "Zone", "ZoneLimits", "iso_table",
           "shaft_limits", "zone_limits"]


class MachineGroup(Enum):
    """ISO 20816-3 machine group (group 1: > 300 kW; group 2: 15-300 kW)."""

    GROUP1 = "group1"
    GROUP2 = "group2"


class Foundation(Enum):
    """Support flexibility: rigid when the lowest support resonance is >= 1.25 x the main
    excitation frequency, else flexible."""

    RIGID = "rigid"
    FLEXIBLE = "flexible"


class Zone(Enum):
    """Evaluation zone (A best, D worst)."""

    A = "A"
    B = "B"
    C = "C"
    D = "D"

    @property
    def rank(self) -> int:
        """0 for A ... 3 for D."""
        return "ABCD".index(self.value)


@cache
def iso_table() -> dict[str, Any]:
    """The whole zone table (``source``, ``unit``, ``band_hz``, ``group1.rigid.ab`` ...)."""
    text = resources.files("rotorcm").joinpath("standards", "iso20816_3.toml").read_text("utf-8")
    return tomllib.loads(text)


def _zone_of(value: float, ab: float, bc: float, cd: float) -> Zone:
    """Zone of ``value`` between the boundaries A/B, B/C, C/D; a boundary value is in the
    lower zone."""
    if value <= ab:
        return Zone.A
    if value <= bc:
        return Zone.B
    return Zone.C if value <= cd else Zone.D


@dataclass(frozen=True, slots=True)
class ZoneLimits:
    """Zone boundaries of velocity r.m.s. (m/s) of one machine group and foundation.

    Attributes
    ----------
    ab_m_s, bc_m_s, cd_m_s : float
        Upper limits of zones A, B and C (m/s), increasing.
    machine_group : MachineGroup
    foundation : Foundation
    source : str
        Where the numbers come from.
    """

    ab_m_s: float
    bc_m_s: float
    cd_m_s: float
    machine_group: MachineGroup = MachineGroup.GROUP2
    foundation: Foundation = Foundation.RIGID
    source: str = ""

    def __post_init__(self) -> None:
        check_range("ab_m_s", self.ab_m_s, 0.0, 1.0, lo_open=True)
        check_range("bc_m_s", self.bc_m_s, self.ab_m_s, 1.0, lo_open=True)
        check_range("cd_m_s", self.cd_m_s, self.bc_m_s, 1.0, lo_open=True)

    def zone(self, velocity_rms_m_s: float) -> Zone:
        """Zone of a velocity r.m.s. (m/s); a value on a boundary is in the lower zone.

        Raises
        ------
        ParameterError
            The level is negative or not finite.
        """
        v = check_range("velocity_rms_m_s", velocity_rms_m_s, 0.0)
        return _zone_of(v, self.ab_m_s, self.bc_m_s, self.cd_m_s)

    def as_dict(self) -> dict[str, object]:
        """``{machine_group, foundation, ab_mm_s, bc_mm_s, cd_mm_s, source}``."""
        return {"machine_group": self.machine_group.value, "foundation": self.foundation.value,
                "ab_mm_s": round(self.ab_m_s * 1e3, 6), "bc_mm_s": round(self.bc_m_s * 1e3, 6),
                "cd_mm_s": round(self.cd_m_s * 1e3, 6), "source": self.source}


def zone_limits(machine_group: MachineGroup | str = MachineGroup.GROUP2,
                foundation: Foundation | str = Foundation.RIGID) -> ZoneLimits:
    """Zone boundaries of ``machine_group`` on ``foundation`` from the table.

    Raises
    ------
    ParameterError
        Unknown machine group or foundation.
    """
    try:
        group = MachineGroup(machine_group)
    except ValueError:
        raise ParameterError("machine_group", machine_group,
                             ", ".join(g.value for g in MachineGroup)) from None
    try:
        found = Foundation(foundation)
    except ValueError:
        raise ParameterError("foundation", foundation,
                             ", ".join(f.value for f in Foundation)) from None
    table = iso_table()
    row = table[group.value][found.value]
    scale = {"mm/s": 1e-3, "m/s": 1.0}[table["unit"]]
    return ZoneLimits(ab_m_s=row["ab"] * scale, bc_m_s=row["bc"] * scale, cd_m_s=row["cd"] * scale,
                      machine_group=group, foundation=found, source=str(table["source"]))


@dataclass(frozen=True, slots=True)
class ShaftLimits:
    """Zone boundaries of relative shaft displacement peak-to-peak at one speed (m).

    ``boundary = coefficient / sqrt(n)`` with ``n`` in r/min (table ``[shaft_displacement]``,
    ISO 7919-3:2009 Annex A); a value on a boundary is in the lower zone.
    """

    ab_m: float
    bc_m: float
    cd_m: float
    speed_rpm: float
    source: str = ""

    def zone(self, displacement_pp_m: float) -> Zone:
        """Zone of a displacement peak-to-peak (m).

        Raises
        ------
        ParameterError
            The value is negative or not finite.
        """
        v = check_range("displacement_pp_m", displacement_pp_m, 0.0)
        return _zone_of(v, self.ab_m, self.bc_m, self.cd_m)


def shaft_limits(shaft_hz: float) -> ShaftLimits:
    """Relative shaft displacement zone boundaries at the shaft speed ``shaft_hz`` (Hz).

    Raises
    ------
    ParameterError
        Speed not positive or not finite.
    """
    f = check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)
    row = iso_table()["shaft_displacement"]
    scale = {"um": 1e-6, "m": 1.0}[row["unit"]]
    root = (60.0 * f) ** 0.5
    return ShaftLimits(ab_m=row["ab"] / root * scale, bc_m=row["bc"] / root * scale,
                       cd_m=row["cd"] / root * scale, speed_rpm=60.0 * f,
                       source=str(row["source"]))
