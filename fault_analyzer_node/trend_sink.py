"""The node's trend store and alarm (no rclpy): with ``trend_db`` set, every analysed window
is appended to the trend store (:mod:`rotorcm.trend.store`) and fed to the velocity-RMS
alarm (:mod:`rotorcm.trend.alarms`), whose state joins the ``/diagnostics`` status.

On start the machine's stored history is replayed through the alarm, so a restarted node
keeps its learned baseline and alarm state. A failed write (disk full, locked) is reported
by :meth:`TrendSink.record` for the node to log and the next window is written as usual.
Alarm levels map onto the status levels as alert -> at least WARN, danger -> ERROR; the
explanation is appended to the status message and the values (``alarm``, ``alarm
explanation``, ``alarm limits alert/danger (mm/s)``).
"""

from __future__ import annotations

import math
import os
import threading

from fault_analyzer_node.levels import SeverityConfig
from fault_analyzer_node.live import WindowResult
from fault_analyzer_node.trend_rows import row_from_diagnosis
from rotorcm.health import Level, Status
from rotorcm.iso20816 import Foundation, MachineGroup, zone_limits
from rotorcm.trend.alarms import (
    AlarmConfig,
    AlarmLevel,
    AlarmState,
    AlarmTracker,
    iso_alarm_config,
)
from rotorcm.trend.store import TrendStore, TrendStoreError

__all__ = ["TrendSink", "severity_from_params", "sink_from_params", "with_alarm"]

_STATUS_LEVEL = {AlarmLevel.NORMAL: Level.OK, AlarmLevel.ALERT: Level.WARN,
                 AlarmLevel.DANGER: Level.ERROR}


def with_alarm(status: Status, alarm: AlarmState | None) -> Status:
    """``status`` raised to the alarm's level (a STALE status stays STALE), the alarm's
    explanation appended to the message and its values added."""
    if alarm is None:
        return status
    level = status.level
    if level is not Level.STALE:
        level = max(level, _STATUS_LEVEL[alarm.level])
    message = status.message
    if alarm.level is not AlarmLevel.NORMAL:
        message = f"{message}; alarm {alarm.message}"
    return Status(Level(level), message, (*status.values, *alarm.diagnostic_values()))


class TrendSink:
    """Trend store and alarm of one machine.

    Parameters
    ----------
    path : str or PathLike
        Trend store file (created when missing).
    machine : str
        Machine id of the rows.
    alarm : AlarmConfig
        Velocity-RMS alarm limits (mm/s).

    Raises
    ------
    TrendStoreError
        The file is not a trend store, or cannot be opened.
    """

    def __init__(self, path: str | os.PathLike[str], machine: str, alarm: AlarmConfig) -> None:
        self.machine = machine
        self.store = TrendStore(path)
        self.tracker = AlarmTracker(alarm)
        self._lock = threading.Lock()
        self.state: AlarmState | None = None
        for row in self.store.rows(machine):
            if math.isfinite(row.velocity_rms_mm_s):
                self.state = self.tracker.update(row.time_ns * 1e-9, row.velocity_rms_mm_s,
                                                 healthy=row.healthy)

    def record(self, result: WindowResult) -> str:
        """Append the window's row and update the alarm; ``""`` or why the row was not
        written (then the alarm is still updated)."""
        d = result.diagnosis
        if d.levels is None:
            return "no overall levels in this window (not trended)"
        row = row_from_diagnosis(d, machine=self.machine, time_ns=result.end_ns)
        error = ""
        try:
            self.store.add([row])
        except TrendStoreError as exc:
            error = str(exc)
        with self._lock:
            try:
                self.state = self.tracker.update(row.time_ns * 1e-9, row.velocity_rms_mm_s,
                                                 healthy=row.healthy)
            except ValueError as exc:  # a window older than the stored history
                error = error or f"alarm not updated: {exc}"
        return error

    def apply(self, status: Status) -> Status:
        """:func:`with_alarm` of the current alarm state."""
        with self._lock:
            return with_alarm(status, self.state)

    def close(self) -> None:
        """Close the store."""
        self.store.close()


def severity_from_params(p: dict) -> SeverityConfig:
    """SeverityConfig of the node parameters ``machine_group`` and ``foundation``."""
    return SeverityConfig(machine_group=MachineGroup(p["machine_group"]),
                          foundation=Foundation(p["foundation"]))


def sink_from_params(p: dict, machine: str) -> TrendSink | None:
    """The node's TrendSink (None when ``trend_db`` is empty): ISO alarm limits of the
    machine group and foundation, baseline learned from 10 healthy windows,
    ``alarm_persistence`` windows."""
    if not p["trend_db"]:
        return None
    limits = zone_limits(p["machine_group"], p["foundation"])
    return TrendSink(p["trend_db"], machine,
                     iso_alarm_config(limits, persistence=p["alarm_persistence"]))
