"""The node's trend store and alarm (no rclpy): with ``trend_db`` set, every analysed window
is appended to the trend store (:mod:`rotorcm.trend.store`) and fed to the alarms of
the trended quantities (:func:`rotorcm.trend.alarms.default_alarm_set`); the worst alarm
joins the ``/diagnostics`` status.

On start the machine's stored history is replayed through the alarm, so a restarted node
keeps its learned baseline and alarm state. A failed write (disk full, locked) is reported
by :meth:`TrendSink.record` for the node to log and the next window is written as usual.
Alarm levels map onto the status levels as alert -> at least WARN, danger -> ERROR; the
explanation is appended to the status message and the values (``alarm``, ``alarm
explanation``, ``alarm limits alert/danger (mm/s)``).
"""

from __future__ import annotations

import os
import threading

from fault_analyzer_node.levels import SeverityConfig
from fault_analyzer_node.live import WindowResult
from fault_analyzer_node.trend_rows import row_from_diagnosis
from rotorcm.health import Level, Status
from rotorcm.iso20816 import Foundation, MachineGroup, zone_limits
from rotorcm.trend.alarms import (
    QUANTITIES,
    AlarmConfig,
    AlarmLevel,
    AlarmSet,
    AlarmState,
    default_alarm_set,
    shaft_absolute,
)
from rotorcm.trend.store import TrendStore, TrendStoreError
from rotorcm.validation import check_range

__all__ = ["TrendSink", "severity_from_params", "sink_from_params", "with_alarm"]

_STATUS_LEVEL = {AlarmLevel.NORMAL: Level.OK, AlarmLevel.ALERT: Level.WARN,
                 AlarmLevel.DANGER: Level.ERROR}


def with_alarm(status: Status, alarm: AlarmState | None,
               others: dict[str, AlarmState] | None = None) -> Status:
    """``status`` raised to the level of ``alarm`` (the worst; a STALE status stays STALE),
    its explanation appended to the message and its values added, plus the values of the
    ``others`` (``{name: state}``, keys prefixed with the name)."""
    if alarm is None:
        return status
    level = status.level
    if level is not Level.STALE:
        level = max(level, _STATUS_LEVEL[alarm.level])
    message = status.message
    if alarm.level is not AlarmLevel.NORMAL:
        message = f"{message}; alarm {alarm.message}"
    extra = [kv for name, st in (others or {}).items()
             for kv in st.diagnostic_values(f"{name} ")]
    return Status(Level(level), message, (*status.values, *alarm.diagnostic_values(), *extra))


class TrendSink:
    """Trend store and alarm of one machine.

    Parameters
    ----------
    path : str or PathLike
        Trend store file (created when missing).
    machine : str
        Machine id of the rows.
    alarms : dict
        ``{quantity key: AlarmConfig}`` (:func:`~rotorcm.trend.alarms.default_alarm_set`).
    period_s : float
        Store at most one row per this many seconds of stream time (0 = every window: with
        a 1 s hop that is 86 400 rows a day); the alarm sees every window.

    Raises
    ------
    TrendStoreError
        The file is not a trend store, or cannot be opened.
    """

    def __init__(self, path: str | os.PathLike[str], machine: str,
                 alarms: dict[str, AlarmConfig], *, period_s: float = 0.0) -> None:
        self.machine = machine
        self.period_ns = round(check_range("trend_period_s", period_s, 0.0, 604800.0) * 1e9)
        self._last_ns: int | None = None
        self.store = TrendStore(path)
        self.alarms = AlarmSet(alarms)
        self._lock = threading.Lock()
        for row in self.store.rows(machine):
            self.alarms.update(row.time_ns * 1e-9, _values(row), healthy=row.healthy,
                               absolute=shaft_absolute(row.shaft_hz))
            self._last_ns = row.time_ns

    @property
    def state(self) -> AlarmState | None:
        """The worst alarm state over the quantities (None before any level)."""
        with self._lock:
            return self.alarms.worst()

    def record(self, result: WindowResult) -> str:
        """Append the window's row and update the alarm; ``""`` or why the row was not
        written (then the alarm is still updated)."""
        d = result.diagnosis
        if d.levels is None:
            return "no overall levels in this window (not trended)"
        row = row_from_diagnosis(d, machine=self.machine, time_ns=result.end_ns)
        error = ""
        due = (self._last_ns is None or row.time_ns < self._last_ns
               or row.time_ns - self._last_ns >= self.period_ns)
        try:
            if due:
                self.store.add([row])
                self._last_ns = row.time_ns
        except TrendStoreError as exc:
            error = str(exc)
        with self._lock:
            try:
                self.alarms.update(row.time_ns * 1e-9, _values(row), healthy=row.healthy,
                                   absolute=shaft_absolute(row.shaft_hz))
            except ValueError as exc:  # a window older than the stored history
                error = error or f"alarm not updated: {exc}"
        return error

    def apply(self, status: Status) -> Status:
        """:func:`with_alarm` of the worst alarm, with the other quantities' values."""
        with self._lock:
            worst = self.alarms.worst()
            others = {QUANTITIES[k][0]: st for k, st in self.alarms.states.items()
                      if st is not worst}
        return with_alarm(status, worst, others)

    def close(self) -> None:
        """Close the store."""
        self.store.close()


def _values(row: object) -> dict[str, float]:
    return {k: getattr(row, k) for k in QUANTITIES}


def severity_from_params(p: dict) -> SeverityConfig:
    """SeverityConfig of the node parameters ``machine_group`` and ``foundation``."""
    return SeverityConfig(machine_group=MachineGroup(p["machine_group"]),
                          foundation=Foundation(p["foundation"]))


def sink_from_params(p: dict, machine: str) -> TrendSink | None:
    """The node's TrendSink (None when ``trend_db`` is empty): velocity RMS against the ISO
    zones of the machine group and foundation, every quantity against its baseline learned
    from 10 healthy windows, ``alarm_persistence`` windows."""
    if not p["trend_db"]:
        return None
    limits = zone_limits(p["machine_group"], p["foundation"])
    return TrendSink(p["trend_db"], machine,
                     default_alarm_set(limits, persistence=p["alarm_persistence"]),
                     period_s=p["trend_period_s"])
