"""fault_analyzer_node.calibration: the monotone, hierarchical score → confidence maps."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.calibration import (
    DEFAULT_MAP_PATH,
    CalibrationContext,
    CalibrationRow,
    ConfidenceCalibration,
    ConfidenceMaps,
    default_calibration,
    ece_noise_floor,
    expected_calibration_error,
)
from rotorcm.errors import ParameterError


def test_isotonic_fit_recovers_a_known_reliability_curve():
    """Hypotheses right with probability score² (an overconfident scorer): the fitted map is
    monotone, near s² and removes most of the calibration error."""
    rng = np.random.default_rng(7)
    s = rng.uniform(0.2, 1.0, 4000)
    right = rng.uniform(size=s.size) < s**2
    cal = ConfidenceCalibration.fit(s, right, min_block=100)
    assert np.all(np.diff(cal.confidences) >= 0) and np.all(np.diff(cal.scores) > 0)
    for x in (0.4, 0.6, 0.8, 0.95):
        assert cal(x) == pytest.approx(x**2, abs=0.07)
    identity = ConfidenceCalibration((0.0, 1.0), (0.0, 1.0))
    assert identity.expected_calibration_error(s, right) > 0.1
    assert cal.expected_calibration_error(s, right) < 0.03
    assert cal(-1.0) == cal(0.0) and cal(2.0) == cal(1.0)


def test_ece_is_the_binned_gap_between_confidence_and_frequency():
    """Two bins: 0.25 right 1 of 2 (gap 0.25), 0.95 right 2 of 2 (gap 0.05): ECE 0.15."""
    assert expected_calibration_error([0.25, 0.25, 0.95, 0.95],
                                      [True, False, True, True]) == pytest.approx(0.15)
    assert expected_calibration_error([], []) == 0.0


def test_a_map_must_be_monotone_and_in_range():
    with pytest.raises(ParameterError, match="monotone"):
        ConfidenceCalibration((0.2, 0.8), (0.9, 0.3))
    with pytest.raises(ParameterError, match="increasing"):
        ConfidenceCalibration((0.8, 0.2), (0.1, 0.3))
    with pytest.raises(ParameterError, match="pairs"):
        ConfidenceCalibration.fit([0.5] * 5, [True] * 5, min_block=20)
    cal = ConfidenceCalibration((0.3, 0.9), (0.2, 0.8), {"seed": 1})
    assert ConfidenceCalibration.from_json(json.loads(json.dumps(cal.as_json()))) == cal
    with pytest.raises(ParameterError, match="group_by"):
        ConfidenceMaps(cal, group_by="weather")
    with pytest.raises(ParameterError, match="sensors"):
        CalibrationContext("ad")


def test_shrinkage_is_the_convex_blend_of_child_and_parent():
    child = ConfidenceCalibration((0.2, 0.8), (0.1, 0.9))
    parent = ConfidenceCalibration((0.5,), (0.5,))
    m = child.shrunk(parent, 0.25)
    for x in (0.0, 0.2, 0.5, 0.8, 1.0):
        assert m(x) == pytest.approx(0.25 * child(x) + 0.75 * parent(x))
    assert np.all(np.diff(m.confidences) >= 0)
    with pytest.raises(ParameterError, match="weight"):
        child.shrunk(parent, 1.5)


def _rows(rng, n, types, reliability, contexts=("d",)):
    """Synthetic hypotheses: type t is right with probability reliability[t](score)."""
    out = []
    for _ in range(n):
        t = types[int(rng.integers(len(types)))]
        ctx = contexts[int(rng.integers(len(contexts)))]
        s = float(rng.uniform(0.2, 1.0))
        out.append(CalibrationRow(t, s, bool(rng.uniform() < reliability(t, ctx, s)), ctx))
    return out


def test_per_type_maps_where_the_data_allow_shrunk_to_the_pooled_map():
    """Type a is right with probability s, type b never, rare type c uses the pooled map; a
    type's map lies between its own frequency and the pooled one, by n/(n + prior)."""
    rng = np.random.default_rng(8)
    rows = (_rows(rng, 400, ["a"], lambda t, c, s: s)
            + _rows(rng, 180, ["b"], lambda t, c, s: 0.0)
            + _rows(rng, 20, ["c"], lambda t, c, s: 1.0))
    maps = ConfidenceMaps.fit(rows, min_block=40, min_type=40, prior=20.0)
    assert set(maps.by_type) == {"a", "b"}
    assert maps("a", 0.9) == pytest.approx(0.9, abs=0.1)
    w = 180 / (180 + 20)
    assert maps("b", 0.9) == pytest.approx((1 - w) * maps.pooled(0.9), abs=1e-6)
    assert maps("c", 0.9) == maps.pooled(0.9)
    b = [r for r in rows if r.fault_type == "b"]
    assert maps.expected_calibration_error(b) < 0.07
    assert maps.pooled.expected_calibration_error([r.score for r in b], [r.right for r in b]) > 0.2
    again = ConfidenceMaps.from_json(json.loads(json.dumps(maps.as_json())))
    assert again("a", 0.5) == pytest.approx(maps("a", 0.5), abs=1e-6)
    assert again.domain == maps.domain == ("displacement", "rotor")


def test_context_maps_separate_evidence_of_different_quality():
    """Type a is reliable with a baseline and a coin toss without: grouped by baseline, each
    cell gets its reliability; the type map alone is off in both."""
    rng = np.random.default_rng(9)
    ctxs = ("d+baseline", "dv", "dva+baseline+journal", "d")

    def rel(t, c, s):
        return 0.95 if "+baseline" in c else 0.5

    rows = _rows(rng, 800, ["a"], rel, ctxs)
    flat = ConfidenceMaps.fit(rows, group_by="none")
    grouped = ConfidenceMaps.fit(rows, group_by="baseline")
    assert set(grouped.by_group) == {"baseline", "no baseline", "a|baseline", "a|no baseline"}
    assert grouped("a", 0.6, "dv+baseline") > 0.85 > 0.6 > grouped("a", 0.6, "dva")
    held = _rows(np.random.default_rng(10), 800, ["a"], rel, ctxs)
    for cell in ("+baseline", "no baseline"):  # calibrated within each evidence context
        sel = [r for r in held if ("+baseline" in r.context) == (cell == "+baseline")]
        assert (grouped.expected_calibration_error(sel) < 0.05
                < 0.15 < flat.expected_calibration_error(sel))


def test_shrinkage_generalises_better_than_raw_per_type_fits_on_fresh_draws():
    """Eight types of nearly the same reliability, 30 hypotheses each per draw: unshrunk
    per-type isotonic fits learn their draws' noise; shrunk to the pooled map they are
    better calibrated on fresh draws (mean over seeded draws)."""
    types = [f"t{i}" for i in range(8)]

    def rel(t, c, s):
        return min(1.0, 0.2 + 0.7 * s + 0.02 * int(t[1:]))

    raw_e, shrunk_e = [], []
    for seed in range(6):
        fit = _rows(np.random.default_rng(100 + seed), 400, types, rel)
        held = _rows(np.random.default_rng(200 + seed), 2000, types, rel)
        raw = ConfidenceMaps.fit(fit, min_block=10, min_type=10, prior=0.0)
        shrunk = ConfidenceMaps.fit(fit, min_block=10, min_type=10, prior=60.0)
        raw_e.append(raw.expected_calibration_error(held))
        shrunk_e.append(shrunk.expected_calibration_error(held))
    assert np.mean(shrunk_e) < np.mean(raw_e)


def test_the_domain_leaves_runs_outside_the_fitting_population_alone():
    cal = ConfidenceMaps(ConfidenceCalibration((0.5,), (0.4,)), domain=("displacement", "rotor"))
    assert cal.applies(CalibrationContext("dva", True, True, True)) == ""
    assert "displacement" in cal.applies(CalibrationContext("a", rotor=True))
    assert "rotor model" in cal.applies(CalibrationContext("d", rotor=False))
    assert ConfidenceMaps(cal.pooled).applies(CalibrationContext("a", rotor=False)) == ""
    for key in ("d", "dv+baseline", "dva+journal", "a+baseline+journal-rotor"):
        assert CalibrationContext.from_key(key).key == key


def test_a_version_1_map_file_still_reads():
    v1 = {"pooled": {"scores": [0.5], "confidences": [0.6]},
          "by_type": {"unbalance": {"scores": [0.2, 0.9], "confidences": [0.3, 0.95]}},
          "provenance": {"seed": 1}}
    m = ConfidenceMaps.from_json(v1)
    assert m("unbalance", 0.9) == pytest.approx(0.95) and m("ball_defect", 0.1) == 0.6
    assert m.domain == () and m.group_by == "none"


def test_the_shipped_map_is_monotone_and_says_where_it_came_from():
    """The map is data with its provenance: fitted by the bench script on recorded seeds,
    judged on others."""
    if not DEFAULT_MAP_PATH.is_file():
        pytest.skip("no calibration map shipped")
    cal = default_calibration()
    assert cal is not None
    p = cal.provenance
    assert p["script"] == "bench/fit_confidence_calibration.py"
    assert p["seed"] and p["hypotheses"] >= 100
    assert not set(map(str, p["seed"])) & set(map(str, p.get("held_out", [])))
    assert cal.domain == ("displacement", "rotor")
    for m in (cal.pooled, *cal.by_type.values(), *cal.by_group.values()):
        assert np.all(np.diff(m.confidences) >= 0)


def test_the_calibrated_confidence_is_the_analyzer_default_with_an_opt_out():
    from fault_analyzer_node.analysis import AnalyzerConfig

    assert AnalyzerConfig().calibration is default_calibration()
    assert AnalyzerConfig(calibration=None).calibration is None


def _unbalance_run():
    fs, f_s = 2000.0, 25.0
    t = np.arange(int(6 * fs)) / fs
    x = np.vstack([50e-6 * np.cos(2 * np.pi * f_s * t), 50e-6 * np.sin(2 * np.pi * f_s * t)])
    x += 1e-7 * np.random.default_rng(3).standard_normal(x.shape)
    return x, fs, f_s


def test_calibration_changes_the_numbers_not_the_diagnosis():
    """Same hypotheses and ranking with and without the map; the reported confidence is the
    map of the rule score in the run's context, which the JSON keeps as ``score``."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze_samples
    from rotorcm.bearings import load_preset
    from rotorcm.signals import Quantity

    x, fs, f_s = _unbalance_run()
    cal = ConfidenceMaps(ConfidenceCalibration((0.2, 1.0), (0.1, 0.6), {"seed": 0}))
    kw = {"quantity": Quantity.DISPLACEMENT, "channel_names": ("disc_x", "disc_y"),
          "shaft_hz": f_s, "bearing": load_preset("jis6306")}
    raw = analyze_samples(x, fs, config=AnalyzerConfig(calibration=None), **kw)
    mapped = analyze_samples(x, fs, config=AnalyzerConfig(calibration=cal), **kw)
    assert raw.faults and [h.type for h in raw.faults] == [h.type for h in mapped.faults]
    for r, m in zip(raw.faults, mapped.faults, strict=True):
        assert m.score == r.confidence
        assert m.confidence == pytest.approx(cal(r.type.value, r.confidence))
        assert m.as_dict()["score"] == round(r.confidence, 3) and "score" not in r.as_dict()
    assert raw.confidence_basis == "score (calibration off)"
    assert mapped.confidence_basis == "calibrated (d-rotor)"


def test_a_run_outside_the_domain_reports_the_scores_and_says_why():
    """An acceleration record without the rotor model (a measured accelerometer) is outside
    the simulated fitting population: the default map leaves its scores alone."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from rotorcm.bearings import load_preset
    from rotorcm.signals import Quantity, VibrationBlock

    x, fs, f_s = _unbalance_run()
    cal = ConfidenceMaps(ConfidenceCalibration((0.2, 1.0), (0.1, 0.6)),
                         domain=("displacement", "rotor"))
    block = VibrationBlock(stamp_ns=0, frame_id="housing", quantity=Quantity.ACCELERATION,
                           unit="m/s^2", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("acc_x", "acc_y"), samples=x * (2 * np.pi * f_s) ** 2)
    bearing = load_preset("jis6306")
    raw = analyze(block, bearing=bearing, shaft_hz=f_s, config=AnalyzerConfig(calibration=None))
    d = analyze(block, bearing=bearing, shaft_hz=f_s, config=AnalyzerConfig(calibration=cal))
    assert [(h.type, h.confidence) for h in d.faults] == [(h.type, h.confidence)
                                                          for h in raw.faults]
    assert all(h.score is None for h in d.faults)
    assert d.confidence_basis.startswith("score (no displacement record")
    assert d.as_json()["confidence_basis"] == d.confidence_basis


def test_the_ece_of_a_finite_sample_has_a_noise_floor():
    """A perfectly calibrated map scores an ECE above 0 on a finite sample, shrinking like
    1/sqrt(n): the floor against which a benchmark's ECE is read."""
    c = np.random.default_rng(11).uniform(0.2, 1.0, 4000)
    small, _ = ece_noise_floor(c[:100])
    large, spread = ece_noise_floor(c)
    assert 0.0 < large < small and small / large == pytest.approx(np.sqrt(40), rel=0.35)
    assert spread > 0.0 and ece_noise_floor([]) == (0.0, 0.0)


def test_rank_maps_tell_the_top_hypothesis_from_the_others():
    """A report's second hypothesis is right less often than its top one at the same score
    (it is mostly a by-product of the first's lines): grouped by rank each gets its own
    reliability, and the analyzer's _report passes the rank."""
    rng = np.random.default_rng(12)
    rows = []
    for _ in range(600):
        s = float(rng.uniform(0.3, 1.0))
        rank = int(rng.uniform() < 0.4)
        p = s if rank == 0 else 0.3 * s
        rows.append(CalibrationRow("a", s, bool(rng.uniform() < p), "d", rank))
    maps = ConfidenceMaps.fit(rows, group_by="rank")
    assert maps("a", 0.9, "d", 0) == pytest.approx(0.9, abs=0.1)
    assert maps("a", 0.9, "d", 1) == pytest.approx(0.27, abs=0.1)
    assert maps.map_of("a", "d", 1) is maps.by_group["a|other"]
    assert maps.map_of("b", "d", 1) is maps.by_group["other"]  # unseen type: its group


def test_a_fluid_film_bearing_is_outside_the_rolling_bearing_population():
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze_samples
    from fault_analyzer_node.unbalance import RotorModel
    from rotorcm.bearings import load_preset, load_preset_table
    from rotorcm.signals import Quantity

    x, fs, f_s = _unbalance_run()
    cal = ConfidenceMaps(ConfidenceCalibration((0.2, 1.0), (0.1, 0.6)),
                         domain=("displacement", "rotor"))
    rotor = RotorModel.from_mapping(load_preset_table("jis6306")["rotor"])
    d = analyze_samples(x, fs, quantity=Quantity.DISPLACEMENT,
                        channel_names=("disc_x", "disc_y"), shaft_hz=f_s,
                        bearing=load_preset("jis6306"),
                        config=AnalyzerConfig(calibration=cal, fluid_film=True, rotor=rotor))
    assert d.confidence_basis.startswith("score (fluid-film bearing")
    assert all(h.score is None for h in d.faults)
