"""Localized defects without an accelerometer: the velocity record's impulsiveness and
envelope (simulated JIS 6306; docs/classification.md §1)."""

from __future__ import annotations

import pytest

from rotorcm.apps.study.accuracy import Scenario, run_scenario


def _scenario(faults, overrides, *, sensors="dv", speed_hz=30.0, seed=11):
    return Scenario(index=0, geometry="jis6306", speed_hz=speed_hz, gap_m=10e-6,
                    residual_m=2e-6, faults=faults, overrides=overrides, size_u=0.5,
                    sensors=sensors, baseline=False, journal=False, noise_frac=0.02,
                    seed=seed)


@pytest.mark.parametrize("speed_hz", [20.0, 45.0])
def test_inner_spall_from_displacement_and_velocity_is_a_localized_defect(speed_hz):
    """A spall's force steps are impulsive in velocity (SK ≫ 1): the run is an inner-race
    defect, not the inner-race waviness its dense comb of torus lines resembles."""
    sc = _scenario(("inner_race_defect",), {"inner_spall_depth_m": 10e-6,
                                            "inner_spall_width_rad": 0.08,
                                            "inner_spall_angle_rad": 0.4},
                   speed_hz=speed_hz)
    out = run_scenario(sc)
    assert not out.error
    assert out.top[0] == "inner_race_defect", out.calls


def test_inner_waviness_from_velocity_is_not_a_localized_defect():
    """A smooth profile is not impulsive: no localized defect is reported."""
    sc = _scenario(("inner_race_waviness",), {"inner_waviness_pmax_m": 1e-6,
                                              "inner_waviness_order": 9,
                                              "inner_waviness_phase_rad": 0.0})
    out = run_scenario(sc)
    assert not out.error
    assert not any(t.endswith("_defect") and c >= 0.3 for t, c in out.calls), out.calls
