"""Alarm state machine: absolute, baseline and rate limits, persistence, hysteresis, the
explanation, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorcm.errors import ParameterError
from rotorcm.iso20816 import zone_limits
from rotorcm.trend.alarms import (
    DAY_S,
    AlarmConfig,
    AlarmLevel,
    AlarmSet,
    AlarmTracker,
    default_alarm_set,
    evaluate,
    evaluate_rows,
    iso_alarm_config,
)


def _levels(states):
    return [s.level for s in states]


def test_absolute_limits_with_persistence():
    cfg = AlarmConfig(alert=4.5, danger=7.1, baseline_windows=0, persistence=2)
    values = [1.0, 5.0, 1.0, 5.0, 5.0, 8.0, 8.0, 8.0]
    got = _levels(evaluate(np.arange(8) * DAY_S, values, cfg))
    N, A, D = AlarmLevel.NORMAL, AlarmLevel.ALERT, AlarmLevel.DANGER
    # one window beyond is not enough; the second consecutive raises
    assert got == [N, N, N, N, A, A, D, D]


def test_hysteresis_keeps_an_alarm_at_the_limit_and_clears_below():
    cfg = AlarmConfig(alert=4.5, baseline_windows=0, persistence=1, hysteresis=0.1)
    # 4.2 is below the limit but above 0.9 * 4.5 = 4.05: the alert holds; 4.0 clears it
    got = _levels(evaluate(np.arange(5) * 3600.0, [5.0, 4.2, 4.4, 4.2, 4.0], cfg))
    A, N = AlarmLevel.ALERT, AlarmLevel.NORMAL
    assert got == [A, A, A, A, N]


def test_baseline_mean_plus_3_sigma_and_6_db():
    rng = np.random.default_rng(3)
    healthy = 1.0 + 0.05 * rng.standard_normal(10)
    mean, sd = healthy.mean(), healthy.std(ddof=1)
    cfg = AlarmConfig(baseline_windows=10, persistence=1)
    t = AlarmTracker(cfg)
    for k, v in enumerate(healthy):
        s = t.update(k * DAY_S, float(v))
    assert s.baseline == pytest.approx((mean, sd))
    assert s.alert == pytest.approx(mean + 3 * sd)
    assert s.danger == pytest.approx(max(mean * 10 ** (6 / 20), mean + 3 * sd))  # +6 dB
    s = t.update(10 * DAY_S, float(mean + 3.5 * sd))
    assert s.level is AlarmLevel.ALERT and "(baseline)" in s.message
    s = t.update(11 * DAY_S, float(mean * 2.1))
    assert s.level is AlarmLevel.DANGER


def test_unhealthy_windows_do_not_teach_the_baseline():
    t = AlarmTracker(AlarmConfig(baseline_windows=10))
    for k in range(20):
        t.update(float(k), 1.0, healthy=k % 2 == 0)
    assert t.baseline == (1.0, 0.0)
    t2 = AlarmTracker(AlarmConfig(baseline_windows=10))
    for k in range(9):
        t2.update(float(k), 1.0)
    assert t2.baseline is None


def test_rate_of_change_alarm_and_explanation():
    cfg = AlarmConfig(alert=4.5, baseline_windows=0, rate_alert_per_day=0.15,
                      rate_window_days=5.0, persistence=1)
    values = [1.0, 1.0, 1.0, 1.0, 1.3, 1.6, 1.9]
    states = evaluate(np.arange(7) * DAY_S, values, cfg)
    assert states[3].level is AlarmLevel.NORMAL
    assert states[-1].level is AlarmLevel.ALERT
    # the fit spans the last 5 days, ends included: days 1..6
    slope = np.polyfit(np.arange(1, 7), values[1:], 1)[0]
    assert states[-1].rate_per_day == pytest.approx(slope)
    assert states[-1].message.startswith("alert: velocity RMS 1.9 mm/s, alert 4.5 mm/s")
    assert f"rising {slope:.3g} mm/s per day" in states[-1].message


def test_the_explanation_of_the_issue():
    cfg = AlarmConfig(alert=4.5, danger=7.1, baseline_windows=0, persistence=1)
    states = evaluate(np.arange(4) * DAY_S, [4.0, 4.3, 4.6, 4.9], cfg)
    assert states[-1].message == ("alert: velocity RMS 4.9 mm/s, alert 4.5 mm/s (absolute), "
                                  "rising 0.3 mm/s per day")
    keys = dict(states[-1].diagnostic_values())
    assert keys["alarm"] == "alert" and keys["alarm limits alert/danger (mm/s)"] == "4.5 / 7.1"


def test_iso_alarm_config_uses_the_zone_boundaries():
    cfg = iso_alarm_config(zone_limits("group1", "rigid"), persistence=3)
    assert (cfg.alert, cfg.danger, cfg.persistence) == pytest.approx((4.5, 7.1, 3))


def test_bad_input_is_refused():
    with pytest.raises(ParameterError, match="baseline_windows"):
        AlarmConfig(baseline_windows=5)
    with pytest.raises(ParameterError, match="danger"):
        AlarmConfig(alert=5.0, danger=4.0)
    with pytest.raises(ParameterError, match="persistence"):
        AlarmConfig(persistence=0)
    t = AlarmTracker(AlarmConfig())
    t.update(10.0, 1.0)
    with pytest.raises(ParameterError, match="time_s"):
        t.update(5.0, 1.0)
    with pytest.raises(ParameterError, match="value"):
        t.update(11.0, math.nan)
    # a history with a missing level keeps the previous state
    states = evaluate([0.0, 1.0], [1.0, math.nan], AlarmConfig())
    assert states[1] is states[0]


def test_alarm_set_tracks_each_quantity_against_its_own_baseline():
    """Velocity steady in zone A; displacement p-p doubles after 10 healthy windows: its
    baseline alarm (+6 dB = danger) is raised, the velocity's is not; worst = displacement."""
    cfgs = default_alarm_set(zone_limits("group2", "rigid"), persistence=1)
    assert cfgs["displacement_pp_um"].alert is None  # baseline only
    rng = np.random.default_rng(11)
    pp = [*(10.0 + 0.2 * rng.standard_normal(10)), 15.0, 21.0]
    values = [{"velocity_rms_mm_s": 1.0, "displacement_pp_um": v,
               "acceleration_rms_m_s2": float("nan")} for v in pp]
    states = evaluate_rows([k * DAY_S for k in range(12)], values, cfgs)
    assert "acceleration_rms_m_s2" not in states[-1]  # never measured: no state
    assert states[-2]["displacement_pp_um"].level is AlarmLevel.ALERT
    assert states[-1]["displacement_pp_um"].level is AlarmLevel.DANGER
    assert states[-1]["displacement_pp_um"].message.startswith(
        "danger: displacement p-p 21 um, danger")
    assert states[-1]["velocity_rms_mm_s"].level is AlarmLevel.NORMAL
    s = AlarmSet(cfgs)
    assert s.worst() is None
    for k, v in enumerate(values):
        s.update(k * DAY_S, v)
    assert s.worst() is s.states["displacement_pp_um"]


def test_displacement_against_the_shaft_zones_at_each_windows_speed():
    """200 um p-p: normal at 1500 r/min (B/C 232 um), alert at 3000 r/min (B/C 164 um),
    danger at 6000 r/min (C/D 170 um): the limits follow each window's speed."""
    from rotorcm.trend.alarms import shaft_absolute

    cfgs = default_alarm_set(zone_limits("group2", "rigid"), baseline_windows=0,
                             persistence=1)
    speeds_hz = [25.0, 50.0, 100.0]
    values = [{"displacement_pp_um": 200.0}] * 3
    states = evaluate_rows([0.0, DAY_S, 2 * DAY_S], values, cfgs, shaft_hz=speeds_hz)
    levels = [s["displacement_pp_um"].level for s in states]
    assert levels == [AlarmLevel.NORMAL, AlarmLevel.ALERT, AlarmLevel.DANGER]
    assert states[1]["displacement_pp_um"].alert == pytest.approx(9000 / math.sqrt(3000))
    assert "(absolute)" in states[2]["displacement_pp_um"].message
    assert shaft_absolute(float("nan")) == {}
    # the override replaces the config's limits for that window only
    t = AlarmTracker(AlarmConfig(alert=10.0, baseline_windows=0, persistence=1))
    assert t.update(0.0, 5.0, absolute=(4.0, None)).level is AlarmLevel.ALERT
    assert t.update(1.0, 5.0).alert == 10.0


def test_no_rate_from_less_than_a_day_of_history():
    """Live windows seconds apart: a slope per day would be noise; the rate needs a day."""
    t = AlarmTracker(AlarmConfig(alert=4.5, baseline_windows=0))
    for k, v in enumerate([1.0, 1.1, 1.0, 1.2, 1.05]):
        s = t.update(k * 2.0, v)
    assert math.isnan(s.rate_per_day) and "per day" not in s.message
    s = t.update(DAY_S, 1.1)
    assert math.isfinite(s.rate_per_day)
