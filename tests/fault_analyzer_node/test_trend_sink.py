"""The node's trend sink without ROS: rows appended per window, the alarm raised from the
ISO limits with persistence, kept across a restart (history replayed), merged into the
status; a foreign file refused."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.live import WindowResult
from fault_analyzer_node.trend_sink import (
    TrendSink,
    severity_from_params,
    sink_from_params,
    with_alarm,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError
from rotorcm.health import Level, Status
from rotorcm.iso20816 import Foundation, MachineGroup
from rotorcm.signals import Quantity, VibrationBlock
from rotorcm.trend.alarms import AlarmLevel, AlarmState
from rotorcm.trend.store import TrendStore, TrendStoreError

FS = 4000.0
DAY_NS = 86_400 * 10**9
PARAMS = {"trend_db": "", "machine_group": "group2", "foundation": "rigid",
          "alarm_persistence": 2, "trend_period_s": 0.0}


def _window(v_rms_mm_s: float, day: int) -> WindowResult:
    """A velocity record of a 40 Hz line of the given r.m.s. plus seeded noise, analysed."""
    rng = np.random.default_rng(day)
    t = np.arange(int(2 * FS)) / FS
    v = (v_rms_mm_s * 1e-3 * math.sqrt(2) * np.sin(2 * math.pi * 40.0 * t)
         + 1e-6 * rng.standard_normal(t.size))
    b = VibrationBlock(stamp_ns=day * DAY_NS, frame_id="m", quantity=Quantity.VELOCITY,
                       unit="m/s", sample_rate_hz=FS, first_sample_index=0,
                       channel_names=("x",), samples=v)
    d = analyze(b, bearing=load_preset("jis6306"), shaft_hz=40.0,
                config=AnalyzerConfig(severity=severity_from_params(PARAMS)))
    return WindowResult(diagnosis=d, window=b, section=None, end_ns=day * DAY_NS + 2 * 10**9)


def test_rows_alarm_restart_and_status(tmp_path):
    db = tmp_path / "t.sqlite"
    sink = sink_from_params({**PARAMS, "trend_db": str(db)}, "m1")
    assert sink is not None
    levels = [1.0, 1.2, 3.0, 3.2, 3.4]  # alert limit 2.8 mm/s (group 2 rigid, B/C)
    for day, v in enumerate(levels):
        assert sink.record(_window(v, day)) == ""
    assert sink.state is not None and sink.state.level is AlarmLevel.ALERT  # 2 windows past
    with TrendStore(db) as s:
        rows = s.rows("m1")
    assert [r.velocity_rms_mm_s for r in rows] == pytest.approx(levels, rel=1e-3)
    assert [r.zone for r in rows] == ["A", "A", "C", "C", "C"]
    sink.close()
    configs = {k: t.config for k, t in sink.alarms.trackers.items()}
    again = TrendSink(db, "m1", configs)  # restart: history replayed
    assert again.state is not None and again.state.level is AlarmLevel.ALERT
    ok = Status(Level.OK, "healthy (period-1 motion)", (("shaft speed (Hz)", "40.000"),))
    merged = again.apply(ok)
    assert merged.level is Level.WARN
    assert "alarm alert: velocity RMS 3.4 mm/s, alert 2.8 mm/s (absolute)" in merged.message
    values = dict(merged.values)
    assert values["alarm"] == "alert"
    # the other quantities' alarms with their names (velocity records: no p-p to trend)
    assert values["acceleration RMS alarm"] == "normal"
    n_healthy = sum(r.healthy for r in rows)  # only healthy windows teach a baseline
    assert (f"learning the baseline ({n_healthy} of 10"
            in values["acceleration RMS alarm explanation"])
    assert "displacement p-p alarm" not in values
    again.close()


def test_with_alarm_levels():
    st = Status(Level.STALE, "no input", ())
    assert with_alarm(st, None) is st
    danger = AlarmState(AlarmLevel.DANGER, "danger: velocity RMS 5 mm/s, danger 4.5 mm/s",
                        5.0, 2.8, 4.5, math.nan, None, "mm/s")
    assert with_alarm(st, danger).level is Level.STALE  # no input: still STALE
    ok = with_alarm(Status(Level.OK, "healthy", ()), danger)
    assert ok.level is Level.ERROR and ok.message.endswith("danger 4.5 mm/s")
    assert dict(ok.values)["alarm limits alert/danger (mm/s)"] == "2.8 / 4.5"
    normal = replace(danger, level=AlarmLevel.NORMAL, message="velocity RMS 1 mm/s")
    warn = with_alarm(Status(Level.WARN, "suspected", ()), normal)
    assert warn.level is Level.WARN and warn.message == "suspected"
    assert sink_from_params(PARAMS, "m") is None
    sev = severity_from_params({**PARAMS, "machine_group": "group1", "foundation": "flexible"})
    assert (sev.machine_group, sev.foundation) == (MachineGroup.GROUP1, Foundation.FLEXIBLE)


def test_a_foreign_file_is_refused(tmp_path):
    f = tmp_path / "x.sqlite"
    f.write_text("mine")
    with pytest.raises(TrendStoreError):
        sink_from_params({**PARAMS, "trend_db": str(f)}, "m")
    assert f.read_text() == "mine"


def test_trend_period_thins_the_rows_not_the_alarm(tmp_path):
    """Windows every 2 days, a row at most every 3 days: rows on days 0, 4, 8; the alarm
    still sees the two windows beyond the limit (days 6 and 8) and is raised."""
    db = tmp_path / "t.sqlite"
    sink = sink_from_params({**PARAMS, "trend_db": str(db), "trend_period_s": 3 * 86400.0},
                            "m")
    assert sink is not None
    for day, v in zip((0, 2, 4, 6, 8), (1.0, 1.0, 1.0, 3.0, 3.2), strict=True):
        sink.record(_window(v, day))
    assert [r.time_ns // DAY_NS for r in sink.store.rows("m")] == [0, 4, 8]
    assert sink.state is not None and sink.state.level is AlarmLevel.ALERT
    sink.close()
    with pytest.raises(ParameterError, match="trend_period_s"):
        TrendSink(db, "m", {}, period_s=-1.0)
