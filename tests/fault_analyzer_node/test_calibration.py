"""fault_analyzer_node.calibration: the monotone score → confidence map."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.calibration import (
    DEFAULT_MAP_PATH,
    ConfidenceCalibration,
    ConfidenceMaps,
    default_calibration,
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


def test_a_map_must_be_monotone_and_in_range():
    with pytest.raises(ParameterError, match="monotone"):
        ConfidenceCalibration((0.2, 0.8), (0.9, 0.3))
    with pytest.raises(ParameterError, match="increasing"):
        ConfidenceCalibration((0.8, 0.2), (0.1, 0.3))
    with pytest.raises(ParameterError, match="pairs"):
        ConfidenceCalibration.fit([0.5] * 5, [True] * 5, min_block=20)
    cal = ConfidenceCalibration((0.3, 0.9), (0.2, 0.8), {"seed": 1})
    assert ConfidenceCalibration.from_json(json.loads(json.dumps(cal.as_json()))) == cal


def test_per_type_maps_where_the_data_allow_and_the_pooled_map_elsewhere():
    """Type a is right with probability s, type b never: each gets its own map when it has
    2 × min_block hypotheses; a rare type c falls back to the pooled map."""
    rng = np.random.default_rng(8)
    s = rng.uniform(0.2, 1.0, 600)
    types = ["a"] * 400 + ["b"] * 180 + ["c"] * 20
    right = np.r_[rng.uniform(size=400) < s[:400], np.zeros(200, bool)]
    maps = ConfidenceMaps.fit(types, s, right, min_block=40)
    assert set(maps.by_type) == {"a", "b"}
    assert maps("a", 0.9) == pytest.approx(0.9, abs=0.1) and maps("b", 0.9) < 0.05
    assert maps("c", 0.9) == maps.pooled(0.9)
    b = slice(400, 580)  # within type b the pooled map is far off, its own map is not
    assert maps.expected_calibration_error(types[b], s[b], right[b]) < 0.05
    assert maps.pooled.expected_calibration_error(s[b], right[b]) > 0.2
    again = ConfidenceMaps.from_json(json.loads(json.dumps(maps.as_json())))
    assert again("a", 0.5) == pytest.approx(maps("a", 0.5), abs=1e-6)


def test_the_shipped_map_is_monotone_and_says_where_it_came_from():
    """The map is data with its provenance: fitted by the bench script on a recorded seed."""
    if not DEFAULT_MAP_PATH.is_file():
        pytest.skip("no calibration map shipped")
    cal = default_calibration()
    assert cal is not None
    p = cal.provenance
    assert p["script"] == "bench/fit_confidence_calibration.py"
    seeds = p["seed"] if isinstance(p["seed"], list) else [p["seed"]]
    assert seeds and all(isinstance(x, int) for x in seeds) and p["hypotheses"] >= 100
    for m in (cal.pooled, *cal.by_type.values()):
        assert np.all(np.diff(m.confidences) >= 0)


def test_calibration_changes_the_numbers_not_the_diagnosis():
    """Same hypotheses and ranking with and without the map; the reported confidence is the
    map of the rule score, which the JSON keeps as ``score``."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze_samples
    from rotorcm.bearings import load_preset
    from rotorcm.signals import Quantity

    fs, f_s = 2000.0, 25.0
    t = np.arange(int(6 * fs)) / fs
    x = np.vstack([50e-6 * np.cos(2 * np.pi * f_s * t), 50e-6 * np.sin(2 * np.pi * f_s * t)])
    x += 1e-7 * np.random.default_rng(3).standard_normal(x.shape)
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
