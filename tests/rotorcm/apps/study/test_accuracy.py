"""rotorcm.apps.study.accuracy: the randomized benchmark's draws, scoring and identifiability."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from rotorcm.apps.study.accuracy import (
    BELOW_NOISE,
    GEOMETRIES,
    Outcome,
    draw_scenarios,
    location,
    run_scenario,
    score,
    summarize,
)


def test_draws_are_reproducible_and_cover_the_envelope():
    a, b = draw_scenarios(11, 400), draw_scenarios(11, 400)
    assert a == b and draw_scenarios(12, 400) != a
    speeds = np.array([s.speed_hz for s in a]) * 60
    gaps = np.array([s.gap_m for s in a])
    assert speeds.min() >= 600 and speeds.max() <= 6000
    assert speeds.min() < 800 and speeds.max() > 5000  # log-uniform fills both ends
    assert gaps.min() >= 5e-6 and gaps.max() <= 25e-6
    assert {s.geometry for s in a} == set(GEOMETRIES)
    assert {s.sensors for s in a} == {"d", "dv", "dva"}
    labels = {s.label for s in a}
    assert "healthy" in labels and any("+" in lab for lab in labels)
    for s in a:
        assert 0.0 <= s.size_u <= 1.0 and 0.0 <= s.noise_frac <= 0.05
        assert 0.0 <= s.residual_m <= 10e-6
        if "eccentricity_m" in s.overrides:
            assert 10e-6 <= s.overrides["eccentricity_m"] <= 200e-6
        if s.primary == "excessive_clearance":
            assert 1.5 <= s.overrides["radial_gap_m"] / s.gap_m <= 4.0
        for k, v in s.overrides.items():
            if k.endswith("pmax_m"):
                assert 0.2e-6 <= v <= 5e-6
            if k.endswith("depth_m"):
                assert 2e-6 <= v <= 30e-6
            if k == "ball_waviness_order":
                assert 2 <= v <= 10
            elif k.endswith("waviness_order"):
                assert 2 <= v <= 40


def test_scoring_rules():
    sc = draw_scenarios(3, 1)[0]
    one = dataclasses.replace(sc, faults=("inner_race_defect",))
    assert score(one, [("inner_race_defect", 0.8), ("unbalance", 0.4)], "") == (True, True)
    assert score(one, [("inner_race_waviness", 0.8)], "") == (False, True)
    assert score(one, [], "") == (False, False)
    two = dataclasses.replace(sc, faults=("unbalance", "ball_waviness"))
    assert score(two, [("ball_waviness", 0.9), ("unbalance", 0.3)], "") == (True, True)
    assert score(two, [("unbalance", 0.9)], "") == (False, False)
    healthy = dataclasses.replace(sc, faults=())
    assert score(healthy, [], "") == (True, True)
    assert score(healthy, [("unbalance", 0.25)], "") == (False, False)
    assert score(one, [], "no effect") == (True, True)
    assert [location(t) for t in ("outer_race_waviness", "ball_defect", "unbalance",
                                  "excessive_clearance", "healthy")] == [
        "outer", "ball", "rotor", "clearance", "none"]


def test_summary_figures_and_last_line_inputs():
    sc = draw_scenarios(5, 1)[0]
    h = dataclasses.replace(sc, faults=(), size_u=1.0)
    f = dataclasses.replace(sc, faults=("unbalance",), size_u=0.9)
    outs = [Outcome(h, calls=[("unbalance", 0.95)]),  # false alarm, confidently wrong
            Outcome(f, calls=[("unbalance", 0.9)], type_right=True, location_right=True)]
    outs[0].type_right = outs[0].location_right = False
    lines, fig = summarize(outs)
    assert fig["false_alarm"] == 1.0 and fig["confidently_wrong"] == 0.5
    assert fig["type_accuracy"] == 0.5
    # reliability: two calls at ~0.9, one right: |0.5 - 0.925| = 0.425
    assert fig["ece"] == pytest.approx(0.425)
    assert any("confusion" in ln for ln in lines)


def test_odd_ball_waviness_has_no_effect_and_is_declinable():
    """Two-point contact: an odd ball-waviness order cancels exactly (docs/classification.md,
    line sets), so the faulty run equals its healthy twin and declining is right."""
    base = draw_scenarios(8, 1)[0]
    sc = dataclasses.replace(base, geometry="jis6306", speed_hz=80.0, gap_m=20e-6,
                             residual_m=2e-6, faults=("ball_waviness",), sensors="d",
                             overrides={"ball_waviness_pmax_m": 3e-6, "ball_waviness_order": 5},
                             baseline=False, journal=False, noise_frac=0.01)
    out = run_scenario(sc, sample_rate_hz=8000.0)
    assert not out.error, out.error
    assert out.declinable.startswith("no effect")
    even = dataclasses.replace(sc, overrides={"ball_waviness_pmax_m": 3e-6,
                                              "ball_waviness_order": 4})
    out_even = run_scenario(even, sample_rate_hz=8000.0)
    assert not out_even.error and out_even.declinable == ""


@pytest.mark.slow
def test_fixed_seed_draw_guards_against_regressions():
    """About 60 scenarios of the randomized benchmark with a fixed seed (the benchmark itself
    draws a new seed each run). The floors are not this seed's figures: they lie 2.5 standard
    errors of a 60-scenario proportion below what three fresh 300-scenario draws measured on
    2026-12-16 (type 0.48-0.50, confidently wrong 0.12-0.14), so only a real regression fails.
    A scenario may fail to run only by the simulator's static-equilibrium limit."""
    from concurrent.futures import ProcessPoolExecutor

    scenarios = draw_scenarios(20261216, 60)
    with ProcessPoolExecutor(max_workers=2) as pool:
        outs = list(pool.map(run_scenario, scenarios, chunksize=2))
    bad = [o.error for o in outs if o.error and "static equilibrium" not in o.error]
    assert not bad, bad
    _, fig = summarize(outs)
    assert fig["type_accuracy"] >= 0.30, fig
    assert fig["confidently_wrong"] <= 0.30, fig


@pytest.mark.parametrize("geometry", sorted(GEOMETRIES))
def test_every_geometry_starts_from_static_equilibrium_at_the_largest_gap(geometry):
    """The draws reach 4 × 25 µm of gap: from the cage start angle of the benchmark (a ball
    at the bottom) the simulator's static solve converges on every geometry; from angle 0
    the 7-ball geometry failed from 25 µm on (4 % of the draws did not run)."""
    from rotor_sim_node.ball_rotor import static_equilibrium
    from rotor_sim_node.params import SimParams
    from rotorcm.apps.study.accuracy import cage_start_angle_rad
    from rotorcm.bearings import load_preset

    preset, geo = GEOMETRIES[geometry]
    nb = int(geo.get("n_balls", load_preset(preset).n_balls))
    start = cage_start_angle_rad(nb)
    # a ball at the bottom (−y): 3π/2 is a ball position modulo the pitch
    assert math.isclose(math.remainder(1.5 * math.pi - start, 2 * math.pi / nb), 0.0,
                        abs_tol=1e-12)
    for gap in (5e-6, 25e-6, 100e-6):
        p = SimParams.from_preset(preset, **geo, radial_gap_m=gap, shaft_speed_hz=30.0,
                                  cage_initial_angle_rad=start)
        q = static_equilibrium(p)
        assert abs(q[2]) < 1e-9  # journal resting on the bottom ball: centred horizontally
        assert q[3] < -gap  # below the housing centre by the gap and the Hertz deflection


def test_two_fault_run_is_not_scored_on_a_fault_no_sensor_shows():
    """Outer-race waviness adds no line: beside an unbalance, without a baseline, only the
    unbalance can be diagnosed, and reporting it is right; with the fault visible both are
    required."""
    sc = dataclasses.replace(draw_scenarios(3, 1)[0],
                             faults=("unbalance", "outer_race_waviness"), baseline=False)
    calls = [("unbalance", 0.99)]
    assert score(sc, calls, "") == (False, False)
    assert score(sc, calls, "", hidden=("outer_race_waviness",)) == (True, True)
    assert score(sc, [], "", hidden=("outer_race_waviness",)) == (False, False)


def test_a_bearing_fault_without_effect_beside_the_unbalance_is_not_required():
    """An odd ball-waviness order cancels in the two-point contact (no effect): beside an
    unbalance it is judged against the unbalance-only twin, so the run is scored on the
    unbalance alone and listed apart with the reason (before, both were required)."""
    base = draw_scenarios(8, 1)[0]
    sc = dataclasses.replace(base, geometry="jis6306", speed_hz=80.0, gap_m=20e-6,
                             residual_m=2e-6, faults=("unbalance", "ball_waviness"),
                             sensors="d", baseline=False, journal=False, noise_frac=0.01,
                             overrides={"eccentricity_m": 40e-6, "ball_waviness_pmax_m": 3e-6,
                                        "ball_waviness_order": 5})
    out = run_scenario(sc, sample_rate_hz=8000.0)
    assert not out.error, out.error
    assert out.declinable == "" and out.hidden == ("ball_waviness",)
    assert out.hidden_reason.startswith("no effect beside the unbalance")
    assert out.type_right == ("unbalance" in [t for t, _ in out.calls])
    lines, _ = summarize([out])
    assert any("without their ball_waviness (no effect beside the unbalance" in ln
               for ln in lines), lines


def test_a_fault_below_the_sensor_noise_is_declinable_and_a_right_call_still_counts():
    """Detectability: an inner-race waviness of 0.1 nm changes its strongest line less than
    the 5 % sensor noise's spectrum floor (-3 dB measured), so no method can see it; without
    sensor noise the same fault is diagnosable (strongest change +inf)."""
    base = draw_scenarios(8, 1)[0]
    sc = dataclasses.replace(base, geometry="jis6306", speed_hz=20.0, gap_m=20e-6,
                             residual_m=2e-6, faults=("inner_race_waviness",), sensors="d",
                             baseline=False, journal=False, noise_frac=0.05,
                             overrides={"inner_waviness_pmax_m": 1e-10,
                                        "inner_waviness_order": 23})
    out = run_scenario(sc, sample_rate_hz=8000.0)
    assert not out.error, out.error
    assert out.declinable == BELOW_NOISE and out.change_db < 0.0
    quiet = run_scenario(dataclasses.replace(sc, noise_frac=0.0), sample_rate_hz=8000.0)
    assert quiet.declinable == "" and quiet.change_db == math.inf
    one = dataclasses.replace(sc, faults=("inner_race_defect",))
    assert score(one, [], BELOW_NOISE) == (True, True)
    assert score(one, [("inner_race_defect", 0.6)], BELOW_NOISE) == (True, True)
    assert score(one, [("unbalance", 0.6)], BELOW_NOISE) == (False, False)
    assert score(one, [("inner_race_defect", 0.6)], "no effect") == (False, False)


# issue 15 item 5 (h6): saved rows of the benchmark and the calibration refit from them
def _synthetic_outcomes(seed: int, n: int) -> list[Outcome]:
    """Drawn scenarios with fabricated calls (no simulation): the injected type, with
    probability score² (an overconfident scorer), else another type drawn at random."""
    from rotorcm.apps.study.accuracy import _SINGLE

    rng = np.random.default_rng(seed)
    outs = []
    for sc in draw_scenarios(seed, n):
        s = float(rng.uniform(0.3, 1.0))
        if sc.faults and rng.uniform() < s**2:
            t = sc.faults[-1]
        else:
            others = [x for x in _SINGLE if x not in sc.faults]
            t = others[int(rng.integers(len(others)))]
        outs.append(Outcome(sc, calls=[(t, s)], scores=[s], change_db=float("inf")))
    return outs


def test_outcome_rows_round_trip_and_remap_from_the_scores():
    from fault_analyzer_node.calibration import ConfidenceCalibration, ConfidenceMaps
    from rotorcm.apps.study.accuracy import (
        calibrated_outcome,
        outcome_from_record,
        outcome_record,
        scenario_context,
    )

    o = _synthetic_outcomes(3, 1)[0]
    o.calls = [(o.calls[0][0], 0.42)]  # a calibrated confidence beside the score
    back = outcome_from_record(json.loads(json.dumps(outcome_record(o))))
    assert back.scenario == o.scenario and back.calls == o.calls and back.scores == o.scores
    assert back.change_db == math.inf
    maps = ConfidenceMaps(ConfidenceCalibration((0.0, 1.0), (0.0, 0.5)))
    c = calibrated_outcome(back, maps)
    assert c.calls[0][1] == pytest.approx(0.5 * o.scores[0]) and back.calls == o.calls
    assert calibrated_outcome(back, None).calls[0][1] == o.scores[0]
    assert scenario_context(o.scenario).startswith(o.scenario.sensors)


def _fit_script():
    import importlib.util
    import sys

    from rotorcm.paths import repo_root

    path = repo_root() / "bench" / "fit_confidence_calibration.py"
    spec = importlib.util.spec_from_file_location("fit_confidence_calibration", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fit_confidence_calibration", mod)
    spec.loader.exec_module(mod)
    return mod


def test_the_calibration_refits_from_saved_rows_and_judges_held_out_seeds(tmp_path, capsys):
    """bench/fit_confidence_calibration.py --from-rows ... --eval-rows ...: the map of the
    fitting rows is written (monotone, with its provenance) and lowers the held-out ECE of
    the overconfident scores; an existing map is kept without --force."""
    from fault_analyzer_node.calibration import ConfidenceMaps
    from rotorcm.apps.study.accuracy import outcome_record

    files = []
    for seed in (1, 2, 3, 4):
        f = tmp_path / f"{seed}.jsonl"
        f.write_text("".join(json.dumps(outcome_record(o)) + "\n"
                             for o in _synthetic_outcomes(seed, 300)))
        files.append(f)
    out = tmp_path / "map.json"
    fit = _fit_script()
    assert fit.main(["--from-rows", *map(str, files[:2]), "--eval-rows",
                     *map(str, files[2:]), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    held = [ln for ln in text.splitlines() if ln.strip().startswith("all held out")]
    raw_ece = float(held[0].split("ece ")[1].split()[0])
    map_ece = float(held[1].split("ece ")[1].split()[0])
    assert map_ece < 0.05 < raw_ece and "held_out_ece:" in text
    maps = ConfidenceMaps.from_json(json.loads(out.read_text()))
    assert maps.provenance["seed"] == [1, 2] and maps.provenance["held_out"] == [3, 4]
    assert maps.provenance["hypotheses"] == 600
    before = out.read_text()
    with pytest.raises(SystemExit):
        fit.main(["--from-rows", str(files[0]), "--out", str(out)])
    with pytest.raises(SystemExit):  # a file both fitted on and held out
        fit.main(["--from-rows", str(files[0]), "--eval-rows", str(files[0]), "--dry-run",
                  "--out", str(out)])
    assert out.read_text() == before
