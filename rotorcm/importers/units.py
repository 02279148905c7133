"""Units of imported vibration samples: what quantity a unit measures and its factor to SI.

The bags hold SI samples (``Quantity.si_unit``: m, m/s, m/s^2, N). A unit label (from
``--unit`` or the file: UFF ordinate label, TDMS ``unit_string``) is normalised (``µm``,
``μm`` and ``um``; ``m/s²``, ``m/s^2``, ``m/s**2`` and ``m/s/s``; case-insensitive) and
looked up in :data:`UNITS`.

Factors: exact definitions of the inch (0.0254 m), the foot (0.3048 m), standard gravity
g0 = 9.80665 m/s^2 (3rd CGPM, 1901) and the pound-force (4.4482216152605 N), as tabulated in
NIST SP 811 [1]_.

References
----------
.. [1] A. Thompson, B. N. Taylor, *Guide for the Use of the International System of Units
   (SI)*, NIST Special Publication 811 (2008), appendix B.
"""

from __future__ import annotations

from dataclasses import dataclass

from rotorcm.errors import ParameterError
from rotorcm.importers.cwru import STANDARD_GRAVITY_M_S2
from rotorcm.signals import Quantity

__all__ = ["UNITS", "UnitConversion", "normalise_unit", "unit_conversion"]

_INCH_M = 0.0254
_FOOT_M = 0.3048
_LBF_N = 4.4482216152605

#: normalised unit label -> (quantity, factor to the SI unit of that quantity)
UNITS: dict[str, tuple[Quantity, float]] = {
    # displacement
    "m": (Quantity.DISPLACEMENT, 1.0),
    "mm": (Quantity.DISPLACEMENT, 1e-3),
    "um": (Quantity.DISPLACEMENT, 1e-6),
    "micron": (Quantity.DISPLACEMENT, 1e-6),
    "nm": (Quantity.DISPLACEMENT, 1e-9),
    "mil": (Quantity.DISPLACEMENT, 1e-3 * _INCH_M),
    "mils": (Quantity.DISPLACEMENT, 1e-3 * _INCH_M),
    "in": (Quantity.DISPLACEMENT, _INCH_M),
    # velocity
    "m/s": (Quantity.VELOCITY, 1.0),
    "mm/s": (Quantity.VELOCITY, 1e-3),
    "um/s": (Quantity.VELOCITY, 1e-6),
    "in/s": (Quantity.VELOCITY, _INCH_M),
    "ips": (Quantity.VELOCITY, _INCH_M),
    "ft/s": (Quantity.VELOCITY, _FOOT_M),
    # acceleration
    "m/s^2": (Quantity.ACCELERATION, 1.0),
    "mm/s^2": (Quantity.ACCELERATION, 1e-3),
    "g": (Quantity.ACCELERATION, STANDARD_GRAVITY_M_S2),
    "gn": (Quantity.ACCELERATION, STANDARD_GRAVITY_M_S2),
    "mg": (Quantity.ACCELERATION, 1e-3 * STANDARD_GRAVITY_M_S2),
    "in/s^2": (Quantity.ACCELERATION, _INCH_M),
    "ft/s^2": (Quantity.ACCELERATION, _FOOT_M),
    # force
    "n": (Quantity.FORCE, 1.0),
    "kn": (Quantity.FORCE, 1e3),
    "lbf": (Quantity.FORCE, _LBF_N),
}


def normalise_unit(label: str) -> str:
    """Canonical spelling of a unit label (lower case, ``u`` for micro, ``^2`` for squared)."""
    s = label.strip().replace(" ", "").replace("µ", "u").replace("μ", "u")
    s = s.replace("²", "^2").replace("**", "^").lower()
    if s.endswith("/s/s"):
        s = s[:-4] + "/s^2"
    elif s.endswith("/s2"):
        s = s[:-3] + "/s^2"
    elif s.endswith("/sec"):
        s = s[:-4] + "/s"
    return {"microns": "micron"}.get(s, s)


@dataclass(frozen=True, slots=True)
class UnitConversion:
    """How samples in ``unit`` become SI: ``si = factor * raw``.

    Attributes
    ----------
    unit : str
        The label as given.
    quantity : Quantity
        What the unit measures.
    factor : float
        Multiplier to :attr:`Quantity.si_unit`.
    """

    unit: str
    quantity: Quantity
    factor: float

    @property
    def text(self) -> str:
        """``g * 9.80665 -> m/s^2`` (metadata)."""
        si = self.quantity.si_unit
        return f"none ({si})" if self.factor == 1.0 else f"{self.unit} * {self.factor:.12g} -> {si}"


def unit_conversion(unit: str, quantity: Quantity | None = None) -> UnitConversion:
    """The conversion of ``unit`` to SI, checked against ``quantity`` when given.

    Raises
    ------
    ParameterError
        Unknown unit (lists the known ones), or a unit of another quantity than ``quantity``.
    """
    key = normalise_unit(unit)
    if key not in UNITS:
        raise ParameterError("unit", unit, f"one of {', '.join(UNITS)} (any case; µm = um)")
    q, factor = UNITS[key]
    if quantity is not None and q is not quantity:
        units = ", ".join(k for k, (qq, _) in UNITS.items() if qq is quantity)
        raise ParameterError("unit", unit, f"a unit of {quantity.name.lower()} ({units}); "
                             f"{unit} measures {q.name.lower()}")
    return UnitConversion(unit=unit, quantity=q, factor=factor)
