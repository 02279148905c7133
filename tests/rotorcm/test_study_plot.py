"""Stability map and bifurcation diagram of study results."""

from __future__ import annotations

import pytest
from test_study_cases import tiny_study

from rotorcm.apps.study import ResultStore, StudyResultsError, run_task
from rotorcm.apps.study.plot import MOTION_CLASSES, motion_class, plot_results


@pytest.mark.parametrize(("status", "motion", "label"), [
    ("ok", "period-1", "period-1"), ("ok", "period-2", "period-2"),
    ("ok", "period-5", "period-k≥3"), ("ok", "quasi-periodic", "quasi-periodic"),
    ("ok", "chaotic", "chaotic"), ("ok", "unknown", "unknown"), ("failed", "", "failed"),
])
def test_motion_classes(status, motion, label):
    """Each motion label maps to its map category."""
    assert MOTION_CLASSES[motion_class(status, motion)][0] == label


def test_stability_map_of_a_partial_2d_study(tmp_path):
    """A 2-D study plots (motion + amplitude panels) even with points still missing."""
    spec = tiny_study(tmp_path)
    ResultStore(spec, resume=False).write_task(0, run_task(spec, 0))
    out = plot_results(spec.output, tmp_path / "map.png", amplitude="disc_x_pp_m")
    assert out.stat().st_size > 10_000
    with pytest.raises(StudyResultsError, match="no column 'nope'"):
        plot_results(spec.output, tmp_path / "map.png", amplitude="nope")


def test_plot_refuses_three_active_axes(tmp_path):
    """Three axes with several values cannot be drawn as one map."""
    from test_study_cases import TINY

    text = TINY.replace("values: [0.0, 2.0e-6, 5.0e-6]\n", """values: [0.0, 2.0e-6, 5.0e-6]
  - parameter: disc_damping_n_s_per_m
    values: [2000.0, 2100.0]
""")
    spec = tiny_study(tmp_path, text)
    assert spec.shape == (4, 3, 2)
    ResultStore(spec, resume=False)
    with pytest.raises(StudyResultsError, match="3 axes"):
        plot_results(spec.output, tmp_path / "x.png")
