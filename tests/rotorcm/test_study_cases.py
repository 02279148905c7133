"""Shared study files of the ``test_study_*`` modules (no tests here).

The studies are tiny (few points, short transients, 16 samples per turn) so the cluster
tests stay within their time budget on two shared cores; the physics of the numbers is
checked in ``test_study_evaluate.py`` on the linear-bearing limit.
"""

from __future__ import annotations

from pathlib import Path

from rotorcm.apps.study import StudySpec, parse_study

#: 4 speeds × 3 gaps = 12 points in 6 tasks of 2 (continuation inside a task)
TINY = """\
name: tiny
model: ball_bearing
preset: jis6306
seed: 11
fixed:
  eccentricity_m: 5.0e-5
sweep:
  - parameter: shaft_speed_hz
    grid: {from: 20.0, to: 35.0, steps: 4}
  - parameter: radial_gap_m
    values: [0.0, 2.0e-6, 5.0e-6]
simulation:
  transient_revolutions: 6
  continued_transient_revolutions: 3
  kept_revolutions: 32
  samples_per_revolution: 16
keep:
  poincare: [disc_x, disc_y]
  motion: true
  lines: {channel: disc_x, count: 3}
  amplitude: [disc_x]
execution:
  points_per_task: 2
output: results
"""


def tiny_study(tmp: Path, text: str = TINY, *, output: str = "results") -> StudySpec:
    """Parse ``text`` with its output under ``tmp``."""
    return parse_study(text.replace("output: results", f"output: {output}"), base_dir=tmp)
