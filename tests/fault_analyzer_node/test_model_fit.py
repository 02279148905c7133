"""fault_analyzer_node.model_fit: line levels, the bounded size fit, its intervals, ISO 21940."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.model_fit import (
    SizeParameter,
    balance_grade,
    fit_size,
    floor_limited,
    line_levels_db,
)
from rotorcm.errors import ParameterError

FS = 10_000.0


def _sines(amps, freqs, n=40_000, noise=1e-9, seed=3):
    t = np.arange(n) / FS
    rng = np.random.default_rng(seed)
    x = sum(a * np.sin(2 * np.pi * f * t + 0.3) for a, f in zip(amps, freqs, strict=True))
    return np.atleast_2d(x + noise * rng.standard_normal(n))


def test_line_levels_are_the_sine_amplitudes_between_bins():
    # 37.3 Hz and 412.9 Hz fall between bins of a 4096 segment (2.44 Hz): flat top keeps them
    x = _sines([2e-5, 3e-7], [37.3, 412.9])
    line, floor = line_levels_db(x, FS, [37.3, 412.9, 1500.0], nperseg=4096)
    assert line[0] == pytest.approx(20 * math.log10(2e-5), abs=0.1)
    assert line[1] == pytest.approx(20 * math.log10(3e-7), abs=0.1)
    assert line[2] < 20 * math.log10(3e-7) - 40  # no line there: noise only
    assert np.all(floor < line[:2].min())
    lim = floor_limited(line, floor)
    assert lim[2] == pytest.approx(max(line[2], floor[2]))


def test_line_levels_reject_lines_outside_the_band():
    x = _sines([1.0], [50.0])
    with pytest.raises(ParameterError, match="freqs_hz"):
        line_levels_db(x, FS, [50.0, 6000.0], nperseg=1024)
    with pytest.raises(ParameterError, match="nperseg"):
        line_levels_db(x, FS, [50.0], nperseg=10**6)


P = SizeParameter("pmax_m", "m", 1e-8, 1e-4)


def _power_law(theta):  # two lines growing as θ and θ²: a waviness-like family
    return np.array([20 * math.log10(theta * 3.0), 20 * math.log10(theta**2 * 5e4), -140.0])


@pytest.mark.parametrize("truth", [3e-7, 2.2e-6, 4e-5])
def test_fit_recovers_the_size_of_a_known_forward_model(truth):
    rng = np.random.default_rng(int(truth * 1e9))
    measured = _power_law(truth) + rng.normal(0.0, 0.5, 3)
    est = fit_size(_power_law, measured, P)
    assert est.identifiable
    assert est.low < truth < est.high or abs(math.log10(est.value / truth)) < 0.02
    assert est.value == pytest.approx(truth, rel=0.1)
    assert est.misfit < 1.0  # residuals of 0.5 dB against σ = 1 dB
    assert est.evaluations < 40


def test_a_saturating_response_gives_a_lower_bound():
    # the level stops changing above 1e-5 (a spall deeper than the ball's deflection)
    def forward(theta):
        return np.array([20 * math.log10(min(theta, 1e-5) * 1e3)] * 4)

    est = fit_size(forward, forward(3e-5), P)
    assert not est.identifiable
    assert est.value == est.low and est.high == pytest.approx(P.high)
    assert 3e-6 < est.value <= 1e-5 * 1.01
    assert "≥" in est.text() and "(µm)" in est.text()


def test_a_flat_response_is_not_identifiable_over_the_whole_range():
    est = fit_size(lambda theta: np.array([1.0, 2.0]), np.array([1.0, 2.0]), P)
    assert not est.identifiable
    assert est.low == pytest.approx(P.low) and est.high == pytest.approx(P.high)


def test_a_model_that_cannot_reproduce_the_evidence_has_a_large_misfit():
    est = fit_size(_power_law, np.array([-100.0, -30.0, -140.0]), P)  # contradictory lines
    assert est.misfit > 5.0


def test_fit_rejects_a_forward_model_of_the_wrong_shape():
    with pytest.raises(ParameterError, match="forward"):
        fit_size(lambda theta: np.zeros(2), np.zeros(3), P)
    with pytest.raises(ParameterError, match="forward"):
        fit_size(lambda theta: np.array([np.nan, 0.0, 0.0]), np.zeros(3), P)


def test_size_parameter_bounds_are_validated():
    with pytest.raises(ParameterError, match="high"):
        SizeParameter("x_m", "m", 1e-6, 1e-7)
    with pytest.raises(ParameterError, match="low"):
        SizeParameter("x_m", "m", 0.0, 1e-7)


@pytest.mark.parametrize(("g_mm_s", "grade"), [(0.3, "G 0.4"), (6.3, "G 6.3"), (6.31, "G 16"),
                                               (39.9, "G 40"), (4001.0, "> G 4000")])
def test_balance_grade_is_the_finest_grade_met(g_mm_s, grade):
    shaft_hz = 50.0
    e = g_mm_s / (2 * math.pi * shaft_hz * 1e3)
    g, label = balance_grade(e, shaft_hz)
    assert g == pytest.approx(g_mm_s)
    assert label == grade
    with pytest.raises(ParameterError, match="shaft_hz"):
        balance_grade(e, 0.0)
