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


def _displacement_only_calls(geometry, speed_hz, faults, overrides, *, residual_m, gap_m,
                             noise_frac, seed, duration_s):
    """Simulate a run (1 s of transient discarded, 20 kHz) with displacement probes only and
    no references, add the seeded sensor noise of the benchmark and analyse it (rule
    scores)."""
    import numpy as np

    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.unbalance import RotorModel
    from rotorcm.apps.study.accuracy import GEOMETRIES, _blocks, _simulate
    from rotorcm.bearings import load_preset, load_preset_table

    sc = Scenario(index=0, geometry=geometry, speed_hz=speed_hz, gap_m=gap_m,
                  residual_m=residual_m, faults=faults, overrides=overrides, size_u=0.5,
                  sensors="d", baseline=False, journal=False, noise_frac=noise_frac,
                  seed=seed)
    preset, geo = GEOMETRIES[geometry]
    bearing = load_preset(preset, **geo, radial_gap_m=gap_m)
    rotor = RotorModel.from_mapping(load_preset_table(preset)["rotor"])
    blocks, shaft = _blocks(_simulate(sc, True, 20000.0, duration_s, 1.0), sc,
                            np.random.default_rng(seed))
    cfg = AnalyzerConfig(window_s=min(max(1.0, 75.0 / speed_hz), duration_s / 2),
                         rotor=rotor, calibration=None)
    d = analyze(blocks, bearing=bearing, shaft=shaft, config=cfg)
    return [(h.type.value, h.confidence) for h in d.faults]


@pytest.mark.slow
def test_displacement_only_inner_spall_is_found_from_its_lattice_on_every_channel():
    """h4 (issue 15): an inner spall seen by displacement probes only (JIS 6306, 1560 rpm,
    12 µm, drawn near the benchmark's missed 1505–1525 rpm spalls, not one of them) fills
    h·BPFI + l·f_s with consecutive orders at most BPFI harmonics on the journal probes, while
    the 40 strongest peaks of the disc channel hold two harmonics only: the old rules called
    it healthy, the lattice measured on every channel finds it, and no ball defect."""
    calls = _displacement_only_calls(
        "jis6306", 26.0, ("inner_race_defect",),
        {"inner_spall_depth_m": 12e-6, "inner_spall_width_rad": 0.03,
         "inner_spall_angle_rad": -1.6},
        residual_m=6e-6, gap_m=14e-6, noise_frac=0.02, seed=4243, duration_s=6.0)
    assert calls and calls[0][0] == "inner_race_defect" and calls[0][1] > 0.9, calls
    assert not any(t == "ball_defect" for t, _ in calls), calls


@pytest.mark.slow
def test_displacement_only_ball_spall_is_found_from_its_comb_on_every_channel():
    """h4 (issue 15): a ball spall seen by displacement probes only (SKF 6205, 3000 rpm,
    20 µm, near the benchmark's missed 3253 rpm spall) puts a line at every harmonic of
    2·BSF on the journal probes: the old rules called it ball waviness 1.00, the comb's
    breadth makes it a ball defect, to which the waviness yields."""
    calls = _displacement_only_calls(
        "skf6205", 50.0, ("ball_defect",),
        {"ball_spall_depth_m": 20e-6, "ball_spall_width_rad": 0.05,
         "ball_spall_angle_rad": -2.6},
        residual_m=6e-6, gap_m=20e-6, noise_frac=0.015, seed=4244, duration_s=3.0)
    assert calls and calls[0][0] == "ball_defect" and calls[0][1] > 0.9, calls
    assert not any(t == "ball_waviness" and c >= 0.2 for t, c in calls), calls
