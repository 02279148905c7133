"""One palette for every report figure: colours per line family and fault type, fonts.

Colours are the Okabe–Ito colour-blind-safe set [1]_; a family keeps its colour in every
figure (spectrum markers, envelope markers, legend, diagnosis table), so a reader learns it
once. Fonts are sized for a figure read at 100 % in a browser (axis labels 11 pt).

References
----------
.. [1] M. Okabe, K. Ito, "Color Universal Design (CUD): how to make figures and
   presentations that are friendly to colorblind people", J*Fly, 2008.
"""

from __future__ import annotations

from enum import Enum
from typing import Any

from fault_analyzer_node.families import Family

__all__ = [
    "FAMILY_COLOURS",
    "FAULT_COLOURS",
    "RC_PARAMS",
    "TRACE",
    "TRACE_2",
    "LineKind",
    "family_colour",
    "fault_colour",
]

#: main trace (spectra, time histories: x) and second trace (y)
TRACE = "#1f3552"
TRACE_2 = "#8c4a2f"


class LineKind(Enum):
    """Marker families drawn on spectra (a superset of the analyzer's ``Family``)."""

    SHAFT = "shaft harmonics nX"
    VC = "varying compliance / BPFO"
    BPFI = "BPFI"
    BALL = "ball spin BSF, 2BSF"
    FTF = "cage FTF"
    SIDEBAND = "sidebands"
    SUBHARMONIC = "subharmonics"
    WAVINESS = "waviness family"


FAMILY_COLOURS: dict[LineKind, str] = {
    LineKind.SHAFT: "#E69F00",  # orange
    LineKind.VC: "#0072B2",  # blue
    LineKind.BPFI: "#B2182B",  # dark red (distinct from the shaft orange)
    LineKind.BALL: "#009E73",  # bluish green
    LineKind.FTF: "#CC79A7",  # reddish purple
    LineKind.SIDEBAND: "#8a8a8a",  # grey
    LineKind.SUBHARMONIC: "#6a3d9a",  # dark purple
    LineKind.WAVINESS: "#56B4E9",  # sky blue
}

_FROM_FAMILY = {
    Family.SHAFT: LineKind.SHAFT, Family.VC: LineKind.VC, Family.BPFI: LineKind.BPFI,
    Family.BALL: LineKind.BALL, Family.FTF: LineKind.FTF, Family.SIDEBAND: LineKind.SIDEBAND,
    Family.SUBHARMONIC: LineKind.SUBHARMONIC, Family.WAVINESS: LineKind.WAVINESS,
}

#: fault type (``FaultType.value``) -> the line kind whose colour it wears
_FAULT_KIND: dict[str, LineKind] = {
    "unbalance": LineKind.SHAFT,
    "excessive_clearance": LineKind.SUBHARMONIC,
    "inner_race_waviness": LineKind.WAVINESS,
    "outer_race_waviness": LineKind.VC,
    "ball_waviness": LineKind.BALL,
    "inner_race_defect": LineKind.BPFI,
    "outer_race_defect": LineKind.VC,
    "ball_defect": LineKind.BALL,
    "fluid_film_whirl": LineKind.SUBHARMONIC,
}

FAULT_COLOURS: dict[str, str] = {k: FAMILY_COLOURS[v] for k, v in _FAULT_KIND.items()}

#: matplotlib rc parameters applied (in a context, never globally) to every report figure
RC_PARAMS: dict[str, Any] = {
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.5,
    "xtick.labelsize": 9.0,
    "ytick.labelsize": 9.0,
    "legend.fontsize": 8.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "figure.dpi": 100.0,
    "savefig.dpi": 100.0,
    "lines.linewidth": 1.0,
}


def family_colour(family: Family | LineKind) -> str:
    """Colour of an analyzer :class:`~fault_analyzer_node.families.Family` or a LineKind."""
    kind = family if isinstance(family, LineKind) else _FROM_FAMILY[Family(family)]
    return FAMILY_COLOURS[kind]


def fault_colour(fault_type: str) -> str:
    """Colour of a fault type string (``"inner_race_defect"`` …); grey when unknown."""
    return FAULT_COLOURS.get(fault_type, FAMILY_COLOURS[LineKind.SIDEBAND])
