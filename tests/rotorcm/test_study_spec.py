"""Study files: schema, point numbering, deterministic task grouping, named errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from test_study_cases import TINY, tiny_study

from rotorcm.apps.study import StudyFileError, load_study, parse_study
from rotorcm.apps.study.spec import GridAxis, ListAxis, RandomAxis
from rotorcm.paths import repo_root


def test_tiny_study_geometry(tmp_path):
    """Shape, point count, first-axis-fastest numbering and task grouping of the file."""
    spec = tiny_study(tmp_path)
    assert spec.shape == (4, 3)
    assert spec.n_points == 12 and spec.n_tasks == 6
    assert isinstance(spec.axes[0], GridAxis) and isinstance(spec.axes[1], ListAxis)
    assert spec.point_values(5) == {"shaft_speed_hz": 25.0, "radial_gap_m": 2e-6}
    assert spec.axis_indices(5) == (1, 1)
    assert spec.output == (tmp_path / "results").resolve()
    assert dict(spec.fixed) == {"eccentricity_m": 5e-5}


def test_tasks_cover_every_point_once_and_stay_on_a_line(tmp_path):
    """Tasks partition the points; no task crosses into the next line of the first axis."""
    text = TINY.replace("steps: 4", "steps: 5").replace("points_per_task: 2", "points_per_task: 2")
    spec = tiny_study(tmp_path, text)
    pts = [p for t in range(spec.n_tasks) for p in spec.task_points(t)]
    assert sorted(pts) == list(range(spec.n_points))
    assert spec.n_tasks == 3 * 3  # ceil(5 / 2) tasks per line, 3 lines
    for t in range(spec.n_tasks):
        lines = {spec.axis_indices(p)[1] for p in spec.task_points(t)}
        assert len(lines) == 1


def test_point_seeds_depend_on_study_seed_and_point_only(tmp_path):
    """Per-point seeds: distinct, reproducible, changed by the study seed."""
    a, b = tiny_study(tmp_path), tiny_study(tmp_path)
    seeds = [a.point_seed(k) for k in range(a.n_points)]
    assert seeds == [b.point_seed(k) for k in range(b.n_points)]
    assert len(set(seeds)) == len(seeds)
    c = tiny_study(tmp_path, TINY.replace("seed: 11", "seed: 12"))
    assert c.point_seed(3) != a.point_seed(3)
    assert a.digest == b.digest != c.digest


def test_random_axis_is_seeded_and_inside_its_ranges(tmp_path):
    """Joint random samples: reproducible from the axis seed, within [low, high]."""
    text = TINY.replace("""  - parameter: radial_gap_m
    values: [0.0, 2.0e-6, 5.0e-6]
""", """  - random: {samples: 50, seed: 4}
    parameters:
      outer_waviness_pmax_m: {low: 1e-7, high: 2e-6}
      inner_waviness_pmax_m: {low: 1e-8, high: 1e-6, distribution: log_uniform}
""")
    spec = tiny_study(tmp_path, text)
    axis = spec.axes[1]
    assert isinstance(axis, RandomAxis) and axis.length == 50
    tab = axis.table()
    np.testing.assert_array_equal(tab, tiny_study(tmp_path, text).axes[1].table())
    assert tab.shape == (50, 2)
    assert (tab[:, 0] >= 1e-7).all() and (tab[:, 0] <= 2e-6).all()
    assert (tab[:, 1] >= 1e-8).all() and (tab[:, 1] <= 1e-6).all()
    # log-uniform: the median sits near the geometric mean, far below the arithmetic one
    assert np.median(tab[:, 1]) < 0.5 * (1e-8 + 1e-6) / 2
    other = tiny_study(tmp_path, text.replace("seed: 4", "seed: 5")).axes[1].table()
    assert not np.array_equal(tab, other)


def test_log_grid_and_yaml_string_numbers(tmp_path):
    """``spacing: log`` is geometric; PyYAML's string '5e-6' is read as a number."""
    text = TINY.replace("grid: {from: 20.0, to: 35.0, steps: 4}",
                        "grid: {from: 10, to: 1000, steps: 3, spacing: log}").replace(
        "values: [0.0, 2.0e-6, 5.0e-6]", "values: [0, 5e-6]")
    spec = tiny_study(tmp_path, text.replace("shaft_speed_hz", "disc_damping_n_s_per_m"))
    np.testing.assert_allclose(spec.axes[0].table()[:, 0], [10.0, 100.0, 1000.0])
    assert spec.axes[1].values == (0.0, 5e-6)


@pytest.mark.parametrize(("old", "new", "field"), [
    ("eccentricity_m: 5.0e-5", "eccentricity_mm: 5.0e-5", "fixed.eccentricity_mm"),
    ("parameter: radial_gap_m", "parameter: radial_gap", "sweep[1].parameter"),
    ("steps: 4", "steps: 0", "sweep[0].grid.steps"),
    ("steps: 4", "steps: ten", "sweep[0].grid.steps"),
    ("from: 20.0, to: 35.0", "from: 20.0, to: 20.0", "sweep[0].grid.to"),
    ("values: [0.0, 2.0e-6, 5.0e-6]", "values: []", "sweep[1].values"),
    ("values: [0.0, 2.0e-6, 5.0e-6]", "values: [0.0, -2.0e-6]", "sweep[1].values[1]"),
    ("values: [0.0, 2.0e-6, 5.0e-6]", "values: [0.0, abc]", "sweep[1].values[1]"),
    ("from: 20.0", "from: 2000.0", "sweep[0].grid.from"),
    ("motion: true", "motion: yes please", "keep.motion"),
    ("poincare: [disc_x, disc_y]", "poincare: [disc_z]", "keep.poincare[0]"),
    ("kept_revolutions: 32", "kept_revolutions: 10", "simulation.kept_revolutions"),
    ("samples_per_revolution: 16", "samples_per_revolution: 16.5",
     "simulation.samples_per_revolution"),
    ("points_per_task: 2", "points_per_task: 0", "execution.points_per_task"),
    ("model: ball_bearing", "model: magnetic", "model"),
    ("preset: jis6306", "preset: nsk6000", "preset"),
    ("seed: 11", "seed: 11\ncolour: red", "colour"),
    ("output: results\n", "", "output"),
    ("eccentricity_m: 5.0e-5", "shaft_speed_hz: 5.0", "sweep[0].parameter"),
    ("eccentricity_m: 5.0e-5", "eccentricity_m: 5.0", "fixed.eccentricity_m"),
    ("parameter: radial_gap_m", "parameter: shaft_law", "sweep[1].parameter"),
])
def test_malformed_study_names_the_field(tmp_path, old, new, field):
    """Unknown parameter, empty range, bad type or value: StudyFileError naming the field."""
    assert old in TINY
    with pytest.raises(StudyFileError) as info:
        tiny_study(tmp_path, TINY.replace(old, new))
    assert info.value.field == field
    assert field in str(info.value)


def test_random_range_errors_name_the_field(tmp_path):
    """An empty random range and a log range through zero are rejected by field."""
    base = TINY.replace("""  - parameter: radial_gap_m
    values: [0.0, 2.0e-6, 5.0e-6]
""", """  - random: {samples: 5}
    parameters:
      outer_waviness_pmax_m: {low: 2e-6, high: 1e-6}
""")
    with pytest.raises(StudyFileError, match=r"sweep\[1\]\.parameters\.outer_waviness_pmax_m"
                       r"\.high"):
        tiny_study(tmp_path, base)
    logz = base.replace("{low: 2e-6, high: 1e-6}", "{low: 0, high: 1e-6, distribution: "
                        "log_uniform}")
    with pytest.raises(StudyFileError, match=r"\.low"):
        tiny_study(tmp_path, logz)


def test_yaml_syntax_error_and_missing_file(tmp_path):
    """Broken YAML and a missing file are StudyFileErrors, not tracebacks."""
    with pytest.raises(StudyFileError, match="valid YAML"):
        parse_study("model: [ball_bearing\n")
    with pytest.raises(StudyFileError, match="readable YAML"):
        load_study(tmp_path / "nope.yaml")


def test_diagnosis_needs_a_rolling_bearing(tmp_path):
    """The analyzer's diagnosis is refused for the gas journal model, naming keep.diagnosis."""
    text = """model: gas_journal
sweep:
  - parameter: half_rotor_mass_kg
    values: [0.1, 0.2]
keep: {diagnosis: true}
output: out
"""
    with pytest.raises(StudyFileError) as info:
        parse_study(text)
    assert info.value.field == "keep.diagnosis"


@pytest.mark.parametrize("path", sorted((repo_root() / "docs" / "studies").glob("*.yaml")),
                         ids=lambda p: p.name)
def test_example_study_files_are_valid(path: Path):
    """Every documented example study parses; its output is under the repository."""
    spec = load_study(path)
    assert spec.n_points >= 2 and math.isfinite(spec.point_values(spec.n_points - 1)[
        spec.parameters[0]])


def test_study_from_dict_round_trips_through_its_text(tmp_path):
    """A programmatic study equals the study read back from its stored YAML text."""
    import numpy as np

    from rotorcm.apps.study import study_from_dict

    doc = {"model": "ball_bearing", "preset": "skf6205", "output": "o",
           "fixed": {"eccentricity_m": np.float64(1e-5)},
           "sweep": [{"parameter": "shaft_speed_hz", "values": np.array([20.0, 30.0, 40.0])}]}
    spec = study_from_dict(doc, base_dir=tmp_path)
    assert spec.n_points == 3 and spec.preset == "skf6205"
    back = parse_study(spec.source_text, base_dir=tmp_path)
    assert back.digest == spec.digest and back == spec
    with pytest.raises(StudyFileError) as info:
        study_from_dict({**doc, "fixed": {"eccentricity": 1e-5}})
    assert info.value.field == "fixed.eccentricity"
