"""Alarm state machine of one trended quantity (pure core, no ROS, no clock).

Limits per quantity (:class:`AlarmConfig`), each optional:

- absolute alert and danger limits, e.g. the ISO 20816 zone boundaries (alert on entering
  zone C, danger on entering zone D: :func:`iso_alarm_config`);
- relative to the machine's own healthy baseline, learned from its first
  ``baseline_windows`` (>= 10) healthy windows: alert above ``mean + baseline_sigma·σ``
  (statistical baseline, 3σ by default; σ with ``ddof=1``), danger ``baseline_danger_db``
  above the mean (+6 dB = twice the amplitude, never below the relative alert);
- rate of change: the least-squares slope over the last ``rate_window_days`` days (at
  least 3 windows spanning at least a day, or half the window if shorter) above
  ``rate_alert_per_day`` / ``rate_danger_per_day``.

The limit that applies is the lowest available one. A level is raised after
``persistence`` consecutive windows beyond its limit (minimum persistence) and cleared
after ``persistence`` consecutive windows below ``(1 - hysteresis)`` times it (hysteresis),
so a value hovering at a limit does not toggle the alarm. :meth:`AlarmTracker.update`
explains the state, e.g. ``velocity RMS 4.9 mm/s, alert 4.5 mm/s (absolute), rising
0.3 mm/s per day``. :class:`AlarmSet` tracks several quantities of a window at once
(:func:`default_alarm_set`: velocity r.m.s. against the ISO zones and its baseline,
displacement p-p against the ISO relative-shaft-vibration zones at the window's speed
(:func:`shaft_absolute`) and its baseline, acceleration r.m.s. against its baseline).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from rotorcm.errors import ParameterError
from rotorcm.iso20816 import ZoneLimits, shaft_limits
from rotorcm.validation import check_int, check_range

__all__ = ["QUANTITIES", "AlarmConfig", "AlarmLevel", "AlarmSet", "AlarmState", "AlarmTracker",
           "default_alarm_set", "evaluate", "evaluate_rows", "iso_alarm_config", "shaft_absolute"]

DAY_S = 86400.0


class AlarmLevel(IntEnum):
    """Alarm levels (API 670 names): normal, alert, danger."""

    NORMAL = 0
    ALERT = 1
    DANGER = 2


@dataclass(frozen=True, slots=True)
class AlarmConfig:
    """Limits of one quantity (values and limits in ``unit``).

    Attributes
    ----------
    quantity, unit : str
        Name and unit used in the explanation (e.g. ``velocity RMS``, ``mm/s``).
    alert, danger : float or None
        Absolute limits (None = none).
    baseline_windows : int
        Healthy windows the baseline is learned from (>= 10); 0 = no relative limits.
    baseline_sigma : float
        Relative alert at ``mean + baseline_sigma · σ`` of the baseline.
    baseline_danger_db : float
        Relative danger this many dB above the baseline mean (20 log10 of the ratio).
    rate_alert_per_day, rate_danger_per_day : float or None
        Limits of the rising rate (unit per day); None = none.
    rate_window_days : float
        Span of the slope fit (days).
    hysteresis : float
        An alarm clears below ``(1 - hysteresis) ×`` its limit (0..0.5).
    persistence : int
        Consecutive windows beyond (or back within) a limit that change the state (>= 1).
    """

    quantity: str = "velocity RMS"
    unit: str = "mm/s"
    alert: float | None = None
    danger: float | None = None
    baseline_windows: int = 10
    baseline_sigma: float = 3.0
    baseline_danger_db: float = 6.0
    rate_alert_per_day: float | None = None
    rate_danger_per_day: float | None = None
    rate_window_days: float = 7.0
    hysteresis: float = 0.1
    persistence: int = 2

    def __post_init__(self) -> None:
        for name in ("alert", "danger", "rate_alert_per_day", "rate_danger_per_day"):
            v = getattr(self, name)
            if v is not None:
                check_range(name, v, 0.0, lo_open=True)
        if self.alert is not None and self.danger is not None and self.danger < self.alert:
            raise ParameterError("danger", self.danger, f">= alert = {self.alert:g}")
        if (self.rate_alert_per_day is not None and self.rate_danger_per_day is not None
                and self.rate_danger_per_day < self.rate_alert_per_day):
            raise ParameterError("rate_danger_per_day", self.rate_danger_per_day,
                                 f">= rate_alert_per_day = {self.rate_alert_per_day:g}")
        if self.baseline_windows != 0:
            check_int("baseline_windows", self.baseline_windows, 10, 100_000)
        check_range("baseline_sigma", self.baseline_sigma, 0.0, 20.0, lo_open=True)
        check_range("baseline_danger_db", self.baseline_danger_db, 0.0, 60.0, lo_open=True)
        check_range("rate_window_days", self.rate_window_days, 0.0, 3650.0, lo_open=True)
        check_range("hysteresis", self.hysteresis, 0.0, 0.5)
        check_int("persistence", self.persistence, 1, 10_000)


def iso_alarm_config(limits: ZoneLimits, **kw: object) -> AlarmConfig:
    """Velocity r.m.s. (mm/s) alarms at the ISO 20816 boundaries: alert = B/C (zone C),
    danger = C/D (zone D); ``kw`` sets the other fields."""
    return replace(AlarmConfig(), alert=limits.bc_m_s * 1e3, danger=limits.cd_m_s * 1e3,
                   **kw)  # type: ignore[arg-type]  # fields checked by __post_init__


@dataclass(frozen=True, slots=True)
class AlarmState:
    """Alarm state after one window.

    Attributes
    ----------
    level : AlarmLevel
    message : str
        Explanation (value, the limit that applies and its kind, the trend).
    value : float
        The window's value.
    alert, danger : float
        Limits in force (``inf`` = none).
    rate_per_day : float
        Slope of the recent trend (unit per day; NaN = not enough windows).
    baseline : tuple of float or None
        ``(mean, σ)`` of the learned baseline.
    unit : str
        Unit of the value and limits.
    """

    level: AlarmLevel
    message: str
    value: float
    alert: float
    danger: float
    rate_per_day: float
    baseline: tuple[float, float] | None
    unit: str = ""

    def diagnostic_values(self, prefix: str = "") -> tuple[tuple[str, str], ...]:
        """``/diagnostics`` values: alarm state, explanation, limits (with the unit)."""
        def lim(v: float) -> str:
            return "none" if not math.isfinite(v) else f"{v:.4g}"
        return ((f"{prefix}alarm", self.level.name.lower()),
                (f"{prefix}alarm explanation", self.message),
                (f"{prefix}alarm limits alert/danger ({self.unit})",
                 f"{lim(self.alert)} / {lim(self.danger)}"))


class AlarmTracker:
    """Alarm state of one quantity fed window by window (see the module docstring).

    Parameters
    ----------
    config : AlarmConfig
    """

    def __init__(self, config: AlarmConfig) -> None:
        self.config = config
        self._healthy: list[float] = []
        self.baseline: tuple[float, float] | None = None
        self._recent: deque[tuple[float, float]] = deque()
        self._on = {AlarmLevel.ALERT: False, AlarmLevel.DANGER: False}
        self._count = {AlarmLevel.ALERT: 0, AlarmLevel.DANGER: 0}
        self._last_t: float | None = None
        self._absolute: tuple[float | None, float | None] = (config.alert, config.danger)

    def _limits(self) -> tuple[float, float]:
        c = self.config
        abs_alert, abs_danger = self._absolute
        alert = [abs_alert] if abs_alert is not None else []
        danger = [abs_danger] if abs_danger is not None else []
        if self.baseline is not None:
            mean, sd = self.baseline
            rel_alert = mean + c.baseline_sigma * sd
            alert.append(rel_alert)
            danger.append(max(mean * 10 ** (c.baseline_danger_db / 20), rel_alert))
        a = min(alert, default=math.inf)
        return a, max(min(danger, default=math.inf), a if danger else math.inf)

    def _rate(self, t_s: float) -> float:
        while self._recent and self._recent[0][0] < t_s - self.config.rate_window_days * DAY_S:
            self._recent.popleft()
        if len(self._recent) < 3:
            return math.nan
        t = np.array([p[0] for p in self._recent]) / DAY_S
        v = np.array([p[1] for p in self._recent])
        if np.ptp(t) < min(1.0, self.config.rate_window_days / 2):
            return math.nan  # seconds of history extrapolated to a day are noise
        return float(np.polyfit(t - t[0], v, 1)[0])

    def update(self, time_s: float, value: float, *, healthy: bool = True,
               absolute: tuple[float | None, float | None] | None = None) -> AlarmState:
        """Feed one window: its time (s, any epoch, increasing), value and whether the
        analyzer found the machine healthy (only healthy windows teach the baseline);
        ``absolute`` = ``(alert, danger)`` replaces the config's absolute limits for this
        window (limits that depend on the operating point, e.g. the shaft speed).

        Raises
        ------
        ParameterError
            Non-finite time or value, or a time before the previous window's.
        """
        c = self.config
        if not math.isfinite(time_s):
            raise ParameterError("time_s", time_s, "a finite time (s)")
        if not math.isfinite(value):
            raise ParameterError("value", value, f"a finite {c.quantity} ({c.unit})")
        if self._last_t is not None and time_s < self._last_t:
            raise ParameterError("time_s", time_s, f">= the previous window's {self._last_t:g}")
        self._last_t = time_s
        self._absolute = (c.alert, c.danger) if absolute is None else absolute
        if self.baseline is None and c.baseline_windows and healthy:
            self._healthy.append(value)
            if len(self._healthy) >= c.baseline_windows:
                h = np.asarray(self._healthy)
                self.baseline = (float(h.mean()), float(h.std(ddof=1)))
        self._recent.append((time_s, value))
        rate = self._rate(time_s)
        alert, danger = self._limits()
        rate_lim = {AlarmLevel.ALERT: c.rate_alert_per_day,
                    AlarmLevel.DANGER: c.rate_danger_per_day}
        for level, limit in ((AlarmLevel.ALERT, alert), (AlarmLevel.DANGER, danger)):
            rl = rate_lim[level]
            beyond = value > limit
            fast = rl is not None and math.isfinite(rate) and rate > rl
            back = value <= limit * (1 - c.hysteresis) and not (
                rl is not None and math.isfinite(rate) and rate > rl * (1 - c.hysteresis))
            if not self._on[level]:
                self._count[level] = self._count[level] + 1 if (beyond or fast) else 0
                if self._count[level] >= c.persistence:
                    self._on[level], self._count[level] = True, 0
            else:
                self._count[level] = self._count[level] + 1 if back else 0
                if self._count[level] >= c.persistence:
                    self._on[level], self._count[level] = False, 0
        level = (AlarmLevel.DANGER if self._on[AlarmLevel.DANGER]
                 else AlarmLevel.ALERT if self._on[AlarmLevel.ALERT] else AlarmLevel.NORMAL)
        return AlarmState(level=level, message=self._explain(level, value, alert, danger, rate),
                          value=value, alert=alert, danger=danger, rate_per_day=rate,
                          baseline=self.baseline, unit=c.unit)

    def _kind(self, limit: float, which: str) -> str:
        absolute = self._absolute[0] if which == "alert" else self._absolute[1]
        if absolute is not None and limit == absolute:
            return "absolute"
        return "baseline" if self.baseline is not None else "absolute"

    def _explain(self, level: AlarmLevel, value: float, alert: float, danger: float,
                 rate: float) -> str:
        c = self.config
        parts = [f"{c.quantity} {value:.3g} {c.unit}"]
        if level is AlarmLevel.DANGER:
            parts.append(f"danger {danger:.3g} {c.unit} ({self._kind(danger, 'danger')})")
        elif math.isfinite(alert):
            parts.append(f"alert {alert:.3g} {c.unit} ({self._kind(alert, 'alert')})")
        if math.isfinite(rate):
            word = "rising" if rate > 0 else "falling" if rate < 0 else "steady"
            parts.append(f"{word} {abs(rate):.3g} {c.unit} per day")
        if self.baseline is None and c.baseline_windows:
            parts.append(f"learning the baseline ({len(self._healthy)} of "
                         f"{c.baseline_windows} healthy windows)")
        text = ", ".join(parts)
        return text if level is AlarmLevel.NORMAL else f"{level.name.lower()}: {text}"


def evaluate(times_s: np.ndarray | list[float], values: np.ndarray | list[float],
             config: AlarmConfig, *, healthy: list[bool] | None = None) -> list[AlarmState]:
    """Replay a history through a fresh :class:`AlarmTracker` (one state per window;
    windows with a non-finite value keep the previous state and are not fed)."""
    tracker = AlarmTracker(config)
    out: list[AlarmState] = []
    for k, (t, v) in enumerate(zip(times_s, values, strict=True)):
        if not (math.isfinite(t) and math.isfinite(v)):
            out.append(out[-1] if out else AlarmState(AlarmLevel.NORMAL, "no level",
                                                      math.nan, math.inf, math.inf,
                                                      math.nan, None))
            continue
        out.append(tracker.update(float(t), float(v),
                                  healthy=True if healthy is None else healthy[k]))
    return out


#: trended quantities with alarms: TrendRow field -> (name in explanations, unit)
QUANTITIES: dict[str, tuple[str, str]] = {
    "velocity_rms_mm_s": ("velocity RMS", "mm/s"),
    "displacement_pp_um": ("displacement p-p", "um"),
    "acceleration_rms_m_s2": ("acceleration RMS", "m/s^2"),
}


def default_alarm_set(limits: ZoneLimits, **kw: object) -> dict[str, AlarmConfig]:
    """Alarm limits of every trended quantity: velocity r.m.s. against the ISO zones and its
    baseline (:func:`iso_alarm_config`); displacement p-p and acceleration r.m.s. against
    their own learned baseline (the displacement also against the speed-dependent ISO shaft
    zones when the caller passes them per window, :func:`shaft_absolute`). ``kw`` applies
    to all."""
    out = {"velocity_rms_mm_s": iso_alarm_config(limits, **kw)}
    for key in ("displacement_pp_um", "acceleration_rms_m_s2"):
        name, unit = QUANTITIES[key]
        out[key] = replace(AlarmConfig(quantity=name, unit=unit), **kw)  # type: ignore[arg-type]
    return out


class AlarmSet:
    """One :class:`AlarmTracker` per quantity, fed with a window's values at once.

    Parameters
    ----------
    configs : dict
        ``{quantity key: AlarmConfig}`` (e.g. :func:`default_alarm_set`).
    """

    def __init__(self, configs: dict[str, AlarmConfig]) -> None:
        self.trackers = {k: AlarmTracker(c) for k, c in configs.items()}
        self.states: dict[str, AlarmState] = {}

    def update(self, time_s: float, values: dict[str, float], *, healthy: bool = True,
               absolute: dict[str, tuple[float | None, float | None]] | None = None,
               ) -> dict[str, AlarmState]:
        """Feed one window (a quantity missing or not finite keeps its previous state);
        ``absolute`` = ``{quantity: (alert, danger)}`` of this window (see
        :meth:`AlarmTracker.update`); returns the state of every quantity fed so far.

        Raises
        ------
        ParameterError
            A non-finite time or a time before the previous window's.
        """
        for key, tracker in self.trackers.items():
            v = values.get(key, math.nan)
            if v is not None and math.isfinite(v):
                self.states[key] = tracker.update(time_s, float(v), healthy=healthy,
                                                  absolute=(absolute or {}).get(key))
        return dict(self.states)

    def worst(self) -> AlarmState | None:
        """The state of the highest level (the first quantity among equals), None before
        any window."""
        if not self.states:
            return None
        return max(self.states.values(), key=lambda s: s.level)  # max keeps the first


def shaft_absolute(shaft_hz: float) -> dict[str, tuple[float | None, float | None]]:
    """Absolute limits of the displacement p-p (um) at ``shaft_hz``: alert on entering zone C,
    danger on entering zone D of relative shaft vibration (:func:`rotorcm.iso20816.shaft_limits`);
    none when the speed is unknown."""
    if not (math.isfinite(shaft_hz) and shaft_hz > 0):
        return {}
    lim = shaft_limits(shaft_hz)
    return {"displacement_pp_um": (lim.bc_m * 1e6, lim.cd_m * 1e6)}


def evaluate_rows(times_s: list[float], values: list[dict[str, float]],
                  configs: dict[str, AlarmConfig], *, healthy: list[bool] | None = None,
                  shaft_hz: list[float] | None = None) -> list[dict[str, AlarmState]]:
    """Replay a history through a fresh :class:`AlarmSet`: the states after each window
    (with ``shaft_hz`` per window, the displacement p-p also against the ISO shaft zones,
    :func:`shaft_absolute`)."""
    alarms = AlarmSet(configs)
    return [alarms.update(t, v, healthy=True if healthy is None else healthy[k],
                          absolute=shaft_absolute(shaft_hz[k]) if shaft_hz else None)
            for k, (t, v) in enumerate(zip(times_s, values, strict=True))]
