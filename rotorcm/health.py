"""Map a diagnosis onto a diagnostic status (level, one-line message, key values), no ROS.

Levels follow ros/diagnostics: OK = no fault hypothesis; WARN = a hypothesis below the
confirmation confidence (incipient / low confidence) or a window without a fault verdict
(too short); ERROR = fault confirmed (top confidence ≥ ``confirm_confidence``), a sensor
fault (:func:`sensor_fault_status`) or a failed analysis (:func:`analysis_failed_status`);
STALE = no analyzer input for ``stale_timeout_s``, and "no verdict yet" (collecting the
first window: nothing is known about the machine, which is not OK).

A verdict from before a window restart (gap, looping bag, parameter change) keeps its
level but is marked "re-evaluating" (:func:`previous_verdict_status`): an alarm does not
drop to OK because the window restarted, and an old verdict is never shown as current.
Keys carry units, values are strings, as diagnostic_updater publishes them: every numeric
value's key names its unit, ``(Hz)``, ``(s)``, ``(µm)``, ``(mm/s)``, and ``(0-1)`` for the
dimensionless confidence and severity (:data:`CONFIDENCE_KEY`, :data:`SEVERITY_KEY`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Any

from rotorcm.validation import check_range

__all__ = [
    "CONFIDENCE_KEY",
    "SEVERITY_KEY",
    "HealthPolicy",
    "Level",
    "Status",
    "analysis_failed_status",
    "collecting_status",
    "hardware_id",
    "level_values",
    "no_verdict_status",
    "pending_confirmation_status",
    "previous_verdict_status",
    "sensor_fault_status",
    "stale_status",
    "status_from_diagnosis",
]


#: diagnostics key of the top hypothesis' confidence (dimensionless, 0 to 1)
CONFIDENCE_KEY = "confidence (0-1)"
#: diagnostics key of the top hypothesis' severity (dimensionless, 0 incipient to 1 severe)
SEVERITY_KEY = "severity (0-1)"


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True, slots=True)
class HealthPolicy:
    """Thresholds of the mapping.

    Parameters
    ----------
    warn_confidence : float
        Hypotheses below this confidence are not reported at all (0..1).
    confirm_confidence : float
        Top confidence at or above which the fault counts as confirmed (ERROR), (0..1].
    """

    warn_confidence: float = 0.3
    confirm_confidence: float = 0.6

    def __post_init__(self) -> None:
        check_range("warn_confidence", self.warn_confidence, 0.0, 1.0)
        check_range("confirm_confidence", self.confirm_confidence, self.warn_confidence, 1.0)


@dataclass(frozen=True, slots=True)
class Status:
    """One diagnostic status: level, message and (key, value) strings."""

    level: Level
    message: str
    values: tuple[tuple[str, str], ...]


def _fmt_peaks(peaks: list[dict[str, Any]], n: int = 5) -> str:
    return ", ".join(f"{p.get('label') or '?'}@{p['freq_hz']:.2f}Hz" for p in peaks[:n])


def level_values(diag: dict[str, Any]) -> list[tuple[str, str]]:
    """Diagnostic values of the overall levels and the ISO 20816 zone of a diagnosis in the
    analyzer's JSON contract (``iso20816``, ``overall``; none when absent): the worst
    channel's velocity r.m.s. in its band, zone, and that channel's other levels."""
    iso = diag.get("iso20816")
    if not iso:
        return []
    lo, hi = iso.get("band_hz", (10.0, 1000.0))
    ch = iso["channel"]
    lv = diag.get("overall", {}).get(ch, {})

    def num(v: object, fmt: str = ".4g") -> str:
        return "n/a" if v is None else format(v, fmt)

    return [(f"velocity RMS {lo:g}-{hi:g} Hz (mm/s)", num(iso["velocity_rms_mm_s"], ".3f")),
            ("ISO 20816 zone", f"{iso['zone']} ({iso['machine_group']}, {iso['foundation']} "
                               f"foundation; worst channel {ch})"),
            ("displacement p-p (um)", num(lv.get("displacement_pp_um"), ".2f")),
            ("acceleration RMS (m/s^2)", num(lv.get("acceleration_rms_m_s2"))),
            ("acceleration peak (m/s^2)", num(lv.get("acceleration_peak_m_s2"))),
            ("crest factor (-)", num(lv.get("crest_factor"), ".2f")),
            ("kurtosis (-)", num(lv.get("kurtosis"), ".2f")),
            *_shaft_values(iso.get("shaft_displacement"))]


def _shaft_values(shaft: dict[str, Any] | None) -> list[tuple[str, str]]:
    """The relative-shaft-vibration zone (ISO 7919-3) when the diagnosis has one."""
    if not shaft:
        return []
    return [("shaft displacement zone (ISO 7919-3)",
             f"{shaft['zone']} ({shaft['displacement_pp_um']:.1f} um p-p on {shaft['channel']} "
             f"at {shaft['speed_rpm']:.0f} rpm)")]


def status_from_diagnosis(diag: dict[str, Any], policy: HealthPolicy | None = None) -> Status:
    """Status for a diagnosis in the analyzer's JSON contract.

    Parameters
    ----------
    diag : dict
        ``shaft_hz``, ``vc_hz``, ``motion``, ``faults`` (most likely first), ``peaks``;
        optionally ``unbalance`` (``eccentricity_m``, ``grade_mm_s``) of
        ``Diagnosis.as_json``, shown as the estimated eccentricity (µm) and balance grade
        (mm/s).
    policy : HealthPolicy, optional
        Thresholds (defaults as documented).
    """
    policy = policy or HealthPolicy()
    faults = [f for f in diag.get("faults", []) if f["confidence"] >= policy.warn_confidence]
    values = [
        ("shaft speed (Hz)", f"{diag.get('shaft_hz', float('nan')):.3f}"),
        ("VC frequency (Hz)", f"{diag.get('vc_hz', float('nan')):.3f}"),
        ("motion type", str(diag.get("motion", ""))),
        ("top peaks", _fmt_peaks(list(diag.get("peaks", [])))),
        *level_values(diag),
    ]
    unbalance = diag.get("unbalance") or {}
    if "eccentricity_m" in unbalance:
        values.append(("estimated eccentricity (µm)", f"{unbalance['eccentricity_m'] * 1e6:.2f}"))
    if "grade_mm_s" in unbalance:
        values.append(("balance grade G (mm/s)", f"{unbalance['grade_mm_s']:.2f}"))
    if not faults:
        values.append((CONFIDENCE_KEY, "n/a"))
        return Status(Level.OK, f"healthy ({diag.get('motion', 'unknown')} motion)",
                      tuple(values))
    top = faults[0]
    level = Level.ERROR if top["confidence"] >= policy.confirm_confidence else Level.WARN
    word = "confirmed" if level is Level.ERROR else "suspected"
    values.append((CONFIDENCE_KEY, f"{top['confidence']:.2f}"))
    values.append((SEVERITY_KEY, f"{top.get('severity', 0.0):.2f}"))
    if top.get("wave_order") is not None:
        values.append(("waviness order (lobes)", str(top["wave_order"])))
    values.append(("evidence", str(top.get("evidence", ""))))
    for f in faults[1:4]:
        values.append((f"also: {f['type']}, {CONFIDENCE_KEY}", f"{f['confidence']:.2f}"))
    message = f"{top['type']} {word} (confidence {top['confidence']:.2f})"
    return Status(level, message, tuple(values))


def stale_status(age_s: float | None, timeout_s: float) -> Status:
    """STALE status for input older than ``timeout_s`` (``age_s`` None = never received)."""
    what = "no input received yet" if age_s is None else f"no input for {age_s:.1f} s"
    return Status(Level.STALE, f"{what} (timeout {timeout_s:g} s)",
                  (("input age (s)", "inf" if age_s is None else f"{age_s:.1f}"),))


def collecting_status(buffered_s: float, window_s: float) -> Status:
    """STALE "collecting the first window": input arrives, but no verdict exists yet."""
    return Status(Level.STALE, f"collecting the first window ({buffered_s:.1f} of "
                  f"{window_s:g} s buffered); no verdict yet",
                  (("buffered (s)", f"{buffered_s:.1f}"), ("window (s)", f"{window_s:g}")))


def sensor_fault_status(message: str, values: tuple[tuple[str, str], ...] = ()) -> Status:
    """ERROR for a sensor fault; ``message`` starts with ``sensor fault:``."""
    return Status(Level.ERROR, message, (("fault verdict", "none (sensor fault)"), *values))


def analysis_failed_status(reason: str, values: tuple[tuple[str, str], ...] = ()) -> Status:
    """ERROR ``analysis failed: <reason>`` (the analysis of the latest window raised)."""
    return Status(Level.ERROR, f"analysis failed: {reason}",
                  (("fault verdict", "none (analysis failed)"), *values))


def no_verdict_status(reason: str) -> Status:
    """WARN ``no fault verdict: <reason>`` (the window was analysed but is unfit for one)."""
    return Status(Level.WARN, f"no fault verdict: {reason}", (("fault verdict", "none"),))


def previous_verdict_status(previous: Status, why: str, age_s: float | None = None) -> Status:
    """``previous`` (the last verdict's status) kept at its level, marked as not current.

    Parameters
    ----------
    previous : Status
        Status of the last verdict.
    why : str
        What restarted the window (e.g. ``window restarted: sample-index gap``).
    age_s : float, optional
        Age of that verdict (s).
    """
    age = "" if age_s is None else f", verdict {age_s:.1f} s old"
    return Status(previous.level, f"{previous.message} [previous verdict; re-evaluating: "
                  f"{why}{age}]", (("verdict", f"previous (re-evaluating: {why})"),
                                   *previous.values))


def hardware_id(machine_id: str, namespace: str, *, default: str) -> str:
    """``hardware_id`` of a status: ``machine_id`` when set, else the node namespace
    (``/plant/m1`` → ``plant/m1``), else ``machine_id`` (the default) in the root namespace."""
    if machine_id and machine_id != default:
        return machine_id
    return namespace.strip("/") or machine_id or default


def pending_confirmation_status(current: Status, held: int, needed: int) -> Status:
    """``current`` (an ERROR "confirmed" status) held back to WARN until its fault has been
    the confirmed top hypothesis in ``needed`` consecutive windows (``held`` so far), as
    industrial monitors confirm an alarm before raising it."""
    if current.level is not Level.ERROR or held >= needed:
        return current
    message = current.message.replace(" confirmed ", " suspected ", 1)
    return Status(Level.WARN, f"{message}; awaiting confirmation ({held} of {needed} windows)",
                  (*current.values, ("confirmation (windows)", f"{held} of {needed}")))
