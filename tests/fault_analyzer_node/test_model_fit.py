"""fault_analyzer_node.model_fit: line levels, the bounded size fit, its intervals, ISO 21940."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fault_analyzer_node.model_fit import (
    INTERVAL_Z,
    LOCAL_XTOL_DECADES,
    FitError,
    LocalSearch,
    SizeParameter,
    balance_grade,
    fit_size,
    fit_sizes,
    floor_limited,
    line_levels_db,
    line_phasors,
    linear_size_guess,
    replicate_factor,
    widened,
)
from rotorcm.errors import ParameterError, RotorcmError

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


def test_a_forward_model_failing_everywhere_is_a_fit_error_naming_the_parameter():
    with pytest.raises(FitError, match="pmax_m") as info:
        fit_size(lambda theta: np.array([np.nan, 0.0, 0.0]), np.zeros(3), P)
    assert isinstance(info.value, RotorcmError)  # the application turns it into a note


def test_infeasible_points_are_skipped_and_counted():
    # the integrator "gives up" above 1e-5: those points are excluded, the fit goes on
    def forward(theta):
        if theta > 1e-5:
            raise FitError("diverged")
        return _power_law(theta)

    est = fit_size(forward, _power_law(2e-7), P)
    assert est.value == pytest.approx(2e-7, rel=0.05)
    assert est.infeasible >= 1 and est.evaluations > est.infeasible


Q = (SizeParameter("depth_m", "m", 1e-7, 1e-3), SizeParameter("width_rad", "rad", 1e-3, 1.0))


def _spall_like(theta):
    """Lines whose level grows with depth·width and whose roll-off steepens with width (the
    harmonics of a Gaussian pulse of duration ∝ width): both are identifiable."""
    d, w = theta
    q = np.arange(1, 9)
    return 20 * np.log10(d * w * 1e9) - 20 / math.log(10) * (3.0 * q * w) ** 2 / 2


@pytest.mark.parametrize(("depth", "width"), [(3e-6, 0.04), (2e-5, 0.15)])
def test_two_parameters_are_recovered_jointly_within_their_intervals(depth, width):
    rng = np.random.default_rng(int(depth * 1e8))
    measured = _spall_like((depth, width)) + rng.normal(0.0, 0.3, 8)
    est = fit_sizes(_spall_like, measured, Q, start=[1e-5, 0.03])
    d, w = est
    assert d.parameter == "depth_m" and w.parameter == "width_rad"
    assert d.value == pytest.approx(depth, rel=0.1) and w.value == pytest.approx(width, rel=0.1)
    assert d.low <= depth <= d.high and w.low <= width <= w.high
    assert d.identifiable and w.identifiable and d.misfit == w.misfit < 1.0


def test_the_interval_widens_with_the_residual_scale_and_with_correlated_groups():
    truth = 2.2e-6
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 1.0, 3)
    small = fit_size(_power_law, _power_law(truth) + 0.3 * noise, P)
    large = fit_size(_power_law, _power_law(truth) + 12.0 * noise, P)
    width = [math.log10(e.high / e.low) for e in (small, large)]
    assert width[1] > 2.0 * width[0]  # Σr²/(n−p) scales the covariance (σ floors it)

    def tripled(theta):  # the same three lines seen by three probes
        return np.tile(_power_law(theta), 3)

    m = tripled(truth) + 0.3 * np.tile(noise, 3)
    alone = fit_size(tripled, m, P)
    grouped = fit_size(tripled, m, P, groups=np.tile(np.arange(3), 3))
    ratio = math.log10(grouped.high / grouped.low) / math.log10(alone.high / alone.low)
    assert ratio == pytest.approx(math.sqrt(3.0), rel=0.05)  # n/G = 3 in the variance


def test_the_interval_is_the_gauss_newton_one_at_90_percent():
    # a linear model in u: level = 20 u + c, so J = 20/σ and sd(u) = σ/(20 √n) with s ≤ σ
    def forward(theta):
        return np.full(4, 20.0 * math.log10(theta))

    est = fit_size(forward, forward(1e-6), P)
    half = math.log10(est.high / est.value)
    assert half == pytest.approx(INTERVAL_Z * 1.0 / (20.0 * 2.0), rel=0.02)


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


def test_line_phasors_are_the_levels_and_phases_of_a_one_segment_record():
    """A sine A sin(2π f t + 0.3) between bins: |c| is the level line_levels_db gives for
    one segment, and two records that differ by a known phasor subtract to it."""
    n = 8192
    x1 = _sines([2e-5], [37.3], n=n, noise=0.0)
    x2 = x1 + _sines([5e-6], [37.3], n=n, noise=0.0)[0]  # the same phase: in phase
    c1, bins = line_phasors(x1, FS, [37.3])
    c2, _ = line_phasors(x2, FS, [37.3], bins=bins)
    level, _ = line_levels_db(x1, FS, [37.3], nperseg=n)
    assert 20 * math.log10(abs(c1[0, 0])) == pytest.approx(level[0], abs=1e-9)
    assert abs(c2[0, 0] - c1[0, 0]) == pytest.approx(5e-6, rel=0.02)
    assert abs(c2[0, 0]) / abs(c1[0, 0]) == pytest.approx(1.25, rel=1e-6)  # same bin, phase
    with pytest.raises(ParameterError, match="bins"):
        line_phasors(x1, FS, [37.3], bins=np.zeros((2, 1), dtype=np.int64))


def test_linear_size_guess_inverts_a_linear_phasor_model():
    """Phasors linear in θ (c = c0 + θ g, a healthy line c0 interfering with the fault's):
    the levels at θ* = 2.2 µm are inverted from the runs at 0 and 0.2 µm to the scan's
    0.02-decade step (5 %), misfit ~0; a scan confined to another interval does not reach
    it and says so by its misfit."""
    rng = np.random.default_rng(11)
    c0 = rng.normal(size=6) + 1j * rng.normal(size=6)
    g = (rng.normal(size=6) + 1j * rng.normal(size=6)) * 1e6
    truth = 2.2e-6
    measured = 20 * np.log10(np.abs(c0 + truth * g))
    floor = np.full(6, -200.0)
    par = SizeParameter("inner_waviness_pmax_m", "m", 1e-8, 1e-4)
    est, misfit = linear_size_guess(c0, 0.0, c0 + 2e-7 * g, 2e-7, measured, floor, par)
    assert est == pytest.approx(truth, rel=0.05) and misfit < 0.5
    # the secant form through two nonzero sizes is the same line
    est2, _ = linear_size_guess(c0 + 1e-6 * g, 1e-6, c0 + 3e-6 * g, 3e-6, measured, floor, par)
    assert est2 == pytest.approx(truth, rel=0.05)
    far, far_misfit = linear_size_guess(c0, 0.0, c0 + 2e-7 * g, 2e-7, measured, floor, par,
                                        within=(1e-8, 1e-7))
    assert far <= 1e-7 and far_misfit > 1.0
    with pytest.raises(ParameterError):
        linear_size_guess(c0, 1e-6, c0, 1e-6, measured, floor, par)


def test_a_guess_finds_a_basin_the_grid_steps_over():
    """A level misfit with a narrow basin (0.05 decades wide) between two grid points and a
    broad decoy elsewhere: the grid alone settles in the decoy; a start inside the narrow
    basin (as the phasor interpolation gives) finds the truth."""
    truth, decoy = 2.2e-6, 3e-8

    def forward(theta):
        u = math.log10(theta[0])
        d_true = (u - math.log10(truth)) / 0.05
        d_decoy = (u - math.log10(decoy)) / 1.0
        return np.full(4, min(3.0 * d_true**2, 3.0 + 0.5 * d_decoy**2))

    par = SizeParameter("inner_waviness_pmax_m", "m", 1e-8, 1e-4)
    m = np.zeros(4)
    alone = fit_sizes(forward, m, [par], grid_points=9)[0]
    guided = fit_sizes(forward, m, [par], grid_points=9, guesses=[2.1e-6])[0]
    assert abs(alone.value / truth - 1.0) > 0.2 and alone.misfit > 1.0  # missed
    assert guided.value == pytest.approx(truth, rel=0.02) and guided.misfit < 0.1


def _interfering(theta):
    """Four line levels of a fault line added to healthy lines (a phasor sum: the level dips
    where the fault cancels a healthy line), as the waviness fits see them (dB)."""
    t = theta[0]
    healthy = np.array([2e-7, 5e-8, 1e-8, 0.0])
    gain = np.array([0.4, 1.0, 2.5, 0.05])
    phase = np.array([2.6, 0.4, 1.2, 0.0])
    amp = np.abs(healthy + gain * t * np.exp(1j * phase))
    return 20.0 * np.log10(np.maximum(amp, 1e-15))


@pytest.mark.parametrize("truth", [4e-8, 6.3e-7, 8e-6])
def test_gauss_newton_finds_the_brent_minimum_in_fewer_runs(truth):
    """The secant Gauss–Newton search reaches the minimum the bounded Brent search finds
    (within twice the common tolerance) in fewer forward runs: it steps on the residual
    vector's own Gauss–Newton model instead of narrowing a bracket of the scalar misfit."""
    rng = np.random.default_rng(int(truth * 1e10))
    measured = _interfering([truth]) + rng.normal(0.0, 0.3, 4)
    gn = fit_sizes(_interfering, measured, [P], grid_points=9)[0]
    br = fit_sizes(_interfering, measured, [P], grid_points=9,
                   local_search=LocalSearch.BRENT)[0]
    assert abs(math.log10(gn.value / br.value)) <= 2 * LOCAL_XTOL_DECADES, (gn, br)
    assert gn.value == pytest.approx(truth, rel=0.1)
    assert gn.misfit <= br.misfit + 0.01
    assert gn.evaluations < br.evaluations, (gn.evaluations, br.evaluations)


def test_gauss_newton_is_safeguarded_where_its_step_leaves_the_bracket():
    """A residual that saturates away from the minimum (an arctangent: far from the truth
    its slope vanishes, so the Gauss–Newton step there is decades long and leaves the
    bracket) beside a gentle one: the safeguard (parabola through the bracket, else a
    golden-section step) takes over and the search still converges to the minimum, the
    same one the Brent search finds."""
    truth = 2.26e-5

    def saturating(theta):
        u = math.log10(theta[0] / truth)
        return np.array([5.0 * math.atan(30.0 * u), 0.5 * u + 0.1, -2.0 * math.atan(30.0 * u)])

    par = SizeParameter("radial_gap_m", "m", 1e-6, 1e-3)
    est = fit_sizes(saturating, np.zeros(3), [par], grid_points=9)[0]
    u = np.linspace(-1.0, 1.0, 200_001)
    cost = (29.0 * np.arctan(30.0 * u) ** 2 + (0.5 * u + 0.1) ** 2) / 3.0
    best = truth * 10.0 ** u[int(np.argmin(cost))]
    assert abs(math.log10(est.value / best)) < LOCAL_XTOL_DECADES, (est.value, best)
    br = fit_sizes(saturating, np.zeros(3), [par], grid_points=9,
                   local_search=LocalSearch.BRENT)[0]
    assert abs(math.log10(est.value / br.value)) < 2 * LOCAL_XTOL_DECADES


#: depth (m) beyond which the synthetic spall saturates (the ball leaves the race); off the
#: depth grid's points (two per 0.67 decade over Q's bounds), which lie on the plateau or below
D_SAT = 6e-6


def _saturating_spall(theta):
    """Twelve lines of a spall whose levels stop depending on the depth beyond ``D_SAT``
    (``x = log10(d/D_SAT) ≥ 0``) and whose width trades against the depth below it: the
    levels depend on ``log10 w + 0.3·max(−x, 0)`` (a shallower spall acts wider, 20–40 dB
    per decade of width, as the lines of a pulse whose duration is the width) plus a small
    depth-only term ``b·x²`` for x < 0 (10 dB at a decade). Along the ridge
    ``log10 w + 0.3·(−x) = const`` the misfit changes only through that term."""
    d, w = theta
    m = min(math.log10(d / D_SAT), 0.0)
    a = np.linspace(20.0, 40.0, 12)
    return a * (math.log10(w) - 0.3 * m) + 10.0 * m * m


def test_a_saturating_depth_widens_the_width_interval_by_its_profile():
    """A spall inside the transition (depth 0.63 D_SAT, x = −0.2): the search starts on
    the plateau (width at the plateau's best), where the depth has no gradient, so the
    polish stays there, 15 % wider than the truth; the old interval, the width's conditional
    one at the plateau (±5 %), missed the truth. The profile over the depth's feasible range
    (the ridge down to where the depth term leaves the limit) holds it. Noise-free: the
    truth's misfit is 0; on the plateau the width absorbs most of the 0.4 dB depth term."""
    truth = (D_SAT * 10 ** -0.2, 0.05)
    plateau_w = truth[1] * 10 ** 0.06
    est = fit_sizes(_saturating_spall, _saturating_spall(truth), Q,
                    start=[1e-4, plateau_w])
    d, w = est
    assert w.identifiable and w.low <= truth[1] <= w.high, (w, d)
    assert w.value == pytest.approx(truth[1], rel=0.2)
    # the depth stays a lower bound consistent with the truth (or an interval holding it)
    assert d.low <= truth[0] <= d.high
    # not inflated: the interval stays within the ridge's extent (a factor 2 of the truth)
    assert w.high / w.low < 2.0


def test_a_replicate_with_a_larger_residual_widens_the_interval_about_the_estimate():
    """replicate_factor: √(max(1, S_rep n/(n−p)) / max(1, S n/(n−p))), never below 1;
    widened: the half-widths in log10 θ scale by it, one-sided bounds are kept."""
    assert replicate_factor(0.5, 4.0, 12, 2) == pytest.approx(math.sqrt(4.0 * 12 / 10), rel=1e-9)
    assert replicate_factor(2.0, 8.0, 12, 2) == pytest.approx(2.0)
    assert replicate_factor(4.0, 1.0, 12, 2) == 1.0  # the search's scatter applies
    assert replicate_factor(0.2, 0.5, 12, 2) == 1.0  # both under σ: the floor
    est = fit_size(_power_law, _power_law(2.2e-6) + 0.5, P)
    wide = widened(est, P, 2.0)
    u = math.log10(est.value)
    assert math.log10(wide.high) - u == pytest.approx(2.0 * (math.log10(est.high) - u))
    assert u - math.log10(wide.low) == pytest.approx(2.0 * (u - math.log10(est.low)))
    assert wide.value == est.value and wide.misfit == est.misfit and wide.identifiable
    huge = widened(est, P, 1e4)  # beyond the bounds: clipped, no longer identifiable
    assert huge.low == P.low and huge.high == P.high and not huge.identifiable
    bound = dataclasses.replace(est, identifiable=False, low=est.value)
    assert widened(bound, P, 3.0) is bound
