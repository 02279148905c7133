"""A trend-store row from a diagnosis (no ROS): what ``rotorcm trend add`` and the node's
``trend_db`` append per analysed window (:mod:`rotorcm.trend.store`)."""

from __future__ import annotations

import math

from fault_analyzer_node.analysis import Diagnosis
from rotorcm.trend.store import TrendRow

__all__ = ["TOP_HYPOTHESES", "row_from_diagnosis"]

#: hypotheses kept per row (most likely first)
TOP_HYPOTHESES = 3


def _largest(overall: dict[str, dict[str, float | None]], key: str) -> float:
    vals = [float(x) for v in overall.values() if (x := v.get(key)) is not None]
    return max(vals) if vals else math.nan


def row_from_diagnosis(d: Diagnosis, *, machine: str, time_ns: int,
                       source: str = "") -> TrendRow:
    """Row of one window: levels (the ISO zone's channel for velocity, the largest over
    channels for the others), top hypotheses with confidence and severity, VC-harmonic
    levels of the analysis channel and the envelope defect-family levels (dB)."""
    js = d.as_dict()
    iso = js.get("iso20816") or {}
    overall = js.get("overall") or {}
    faults = js["faults"][:TOP_HYPOTHESES]
    top = faults[0] if faults else None
    vc = d.vc_levels.get(d.channel, {})
    return TrendRow(
        machine=machine, time_ns=int(time_ns), shaft_hz=float(d.shaft_hz),
        velocity_rms_mm_s=float(iso.get("velocity_rms_mm_s", math.nan)),
        zone=str(iso.get("zone", "")), iso_channel=str(iso.get("channel", "")),
        displacement_pp_um=_largest(overall, "displacement_pp_um"),
        acceleration_rms_m_s2=_largest(overall, "acceleration_rms_m_s2"),
        acceleration_peak_m_s2=_largest(overall, "acceleration_peak_m_s2"),
        crest_factor=_largest(overall, "crest_factor"), kurtosis=_largest(overall, "kurtosis"),
        top_fault=str(top["type"]) if top else "",
        top_confidence=float(top["confidence"]) if top else 0.0,
        top_severity=float(top.get("severity", 0.0)) if top else 0.0,
        hypotheses=[{"type": f["type"], "confidence": f["confidence"],
                     "severity": f.get("severity", 0.0)} for f in faults],
        overall=overall, vc_levels={str(q): float(a) for q, a in vc.items()},
        family_levels={view: {k: float(v) for k, v in fam.items() if math.isfinite(v)}
                       for view, fam in d.envelope_db.items()},
        no_verdict=d.no_verdict, source=source)
