"""Motion type on systems with known answers: forced Duffing, two-tone, 401/130, noise.

Duffing ``x'' + δx' + αx + βx³ = γ cos ωt`` integrated with scipy DOP853:

- δ = 0.3, α = −1, β = 1, ω = 1.2 (double well): γ = 0.20 period-1, γ = 0.28 period-2
  (period-doubling cascade towards chaos at γ ≈ 0.3–0.35), as in D. W. Jordan, P. Smith,
  *Nonlinear Ordinary Differential Equations*, 4th ed., OUP 2007, §13.3 (Figs. 13.13–13.15),
  also J. Guckenheimer, P. Holmes, *Nonlinear Oscillations…*, Springer 1983, §2.2;
- Ueda's oscillator δ = 0.05, α = 0, β = 1, γ = 7.5, ω = 1: chaotic (Y. Ueda, "Randomly
  transitional phenomena in the system governed by Duffing's equation", J. Stat. Phys. 20
  (1979) 181–196).

Start (x, x') = (1, 0); 100 forcing periods of transient are discarded.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fault_analyzer_node.motion import (
    MotionKind,
    classify_motion,
    line_power_fraction,
    section_motion,
    zero_one_test,
)
from fault_analyzer_node.poincare import poincare_section
from fault_analyzer_node.spectra import amplitude_spectrum


def duffing(delta, alpha, beta, gamma, omega, n_periods=200, n_skip=100, spp=32):
    """Sampled x(t) (spp samples per forcing period), sample rate, forcing period."""
    period = 2 * np.pi / omega

    def rhs(t, y):
        return [y[1], -delta * y[1] - alpha * y[0] - beta * y[0] ** 3 + gamma * np.cos(omega * t)]

    t_eval = n_skip * period + np.arange(n_periods * spp) * period / spp
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), [1.0, 0.0], t_eval=t_eval, method="DOP853",
                    rtol=1e-7, atol=1e-9)
    assert sol.success
    return sol.y[0], spp / period, period


def _motion(x, fs, period, t0=0.0):
    sec = poincare_section(x, fs, period_s=period, t0_s=t0)
    return classify_motion(sec.points, scale=float(np.std(x)))


@pytest.mark.parametrize(("gamma", "want"), [(0.20, "period-1"), (0.28, "period-2")])
def test_duffing_periodic(gamma, want):
    x, fs, period = duffing(0.3, -1.0, 1.0, gamma, 1.2)
    assert _motion(x, fs, period).label == want


def test_ueda_chaotic():
    x, fs, period = duffing(0.05, 0.0, 1.0, 7.5, 1.0, n_periods=150, n_skip=50)
    m = _motion(x, fs, period)
    assert m.kind is MotionKind.CHAOTIC, m.indicators
    assert m.indicators["k01"] > 0.8


def test_two_tone_quasi_periodic():
    """cos t + 0.5 cos(√2 t) sampled once per 2π: closed curve, K ≈ 0."""
    fs = 64 / (2 * np.pi)
    t = np.arange(300 * 64) / fs
    m = _motion(np.cos(t) + 0.5 * np.cos(np.sqrt(2) * t), fs, 2 * np.pi)
    assert m.label == "quasi-periodic"
    assert abs(m.indicators["k01"]) < 0.2
    assert m.indicators["local_linearity"] < 0.01


def test_401_over_130_is_quasi_periodic_not_period_130():
    """docs/model.md §4.2: f_vc/f_s = 401/130 with unbalance; 200 turns → quasi-periodic."""
    t = np.arange(200 * 64) / 64.0
    x = np.vstack([np.cos(2 * np.pi * t) + 0.3 * np.cos(2 * np.pi * 401 / 130 * t),
                   np.sin(2 * np.pi * t) + 0.3 * np.sin(2 * np.pi * 401 / 130 * t)])
    m = classify_motion(poincare_section(x, 64.0, period_s=1.0).points, scale=1.0)
    assert m.label == "quasi-periodic"


@pytest.mark.parametrize("vc_amplitude, turns", [(0.1, 300), (0.03, 300), (0.012, 100)])
def test_weak_401_over_130_line_is_not_a_near_resonant_period(vc_amplitude, turns):
    """A weak VC line at 401/130 of the shaft speed returns close to its start after 12 turns
    (401·12/130 = 37.015) or 11 turns: the section must not be called period-12 or -11 —
    the return has to hold over the whole record and be small against the section's own
    spread (100 turns, 1.2 %: the case of the JIS 6306 stability map)."""
    t = np.arange(turns * 64) / 64.0
    a = vc_amplitude
    x = np.vstack([np.cos(2 * np.pi * t) + a * np.cos(2 * np.pi * 401 / 130 * t),
                   np.sin(2 * np.pi * t) + a * np.sin(2 * np.pi * 401 / 130 * t)])
    m = classify_motion(poincare_section(x, 64.0, period_s=1.0).points, scale=1.0)
    assert m.label == "quasi-periodic"


def test_noisy_period_2_keeps_its_period():
    """Measurement noise at 0.2 % of the motion does not break a true period-2 return."""
    rng = np.random.default_rng(11)
    pts = np.tile([[1.0, 0.0], [-0.4, 0.7]], (100, 1)) + 2e-3 * rng.standard_normal((200, 2))
    assert classify_motion(pts, scale=1.0).label == "period-2"


def test_period_3_map_and_noise():
    pts = np.tile([[0.0], [1.0], [-0.5]], (40, 1))
    assert classify_motion(pts).label == "period-3"
    noise = np.random.default_rng(5).standard_normal((300, 1))
    m = classify_motion(noise)
    assert m.kind is MotionKind.UNKNOWN and m.indicators["determinism"] > 0.5
    assert classify_motion(np.zeros((5, 1))).kind is MotionKind.UNKNOWN  # too few points


def test_zero_one_logistic_map():
    """Logistic map r = 4 is chaotic (K ≈ 1), r = 3.2 period-2 (K ≈ 0)."""
    def logistic(r, n=600):
        x = np.empty(n)
        x[0] = 0.3
        for i in range(n - 1):
            x[i + 1] = r * x[i] * (1 - x[i])
        return x[100:]
    assert zero_one_test(logistic(4.0)) > 0.8
    assert zero_one_test(logistic(3.55)) < 0.2


def _logistic(n: int) -> np.ndarray:
    x = np.empty(n)
    x[0] = 0.3
    for i in range(1, n):
        x[i] = 4.0 * x[i - 1] * (1.0 - x[i - 1])
    return x


def test_motion_pipeline_uses_the_line_fraction_of_the_spectrum():
    """spectrum -> peaks -> line fraction -> motion: the chaotic logistic map's section is
    chaotic beside its broadband spectrum, quasi-periodic beside a spectrum of two lines
    (rule 4: K is unreliable when all power is in lines), chaotic again when no line is
    given (the lines found by default are the spectrum's peaks)."""
    x = _logistic(2000)
    fs = 1000.0
    t = np.arange(x.size) / fs
    broad = amplitude_spectrum(x - x.mean(), fs)
    tones = amplitude_spectrum(np.sin(2 * np.pi * 50 * t) + 0.5 * np.sin(2 * np.pi * 123 * t), fs)
    pts = x[:500]
    assert section_motion(pts, broad).kind is MotionKind.CHAOTIC
    assert section_motion(pts, tones).kind is MotionKind.QUASI_PERIODIC
    assert section_motion(pts, tones, line_freqs_hz=np.array([])).kind is MotionKind.CHAOTIC
    assert line_power_fraction(tones, 0, np.array([50.0, 123.0])) > 0.99


def test_motion_pipeline_leaves_the_section_harmonics_out():
    """With harmonics_of_hz the lines at the section frequency's harmonics do not count."""
    fs, f_s = 1000.0, 50.0
    t = np.arange(4000) / fs
    rng = np.random.default_rng(11)
    amp = amplitude_spectrum(np.sin(2 * np.pi * f_s * t) + 0.05 * rng.standard_normal(t.size), fs)
    assert line_power_fraction(amp, 0, np.array([f_s])) > 0.9
    assert line_power_fraction(amp, 0, np.array([f_s]), harmonics_of_hz=f_s) < 0.1
# ---- the line set of the window (rules 0a, 0b) ------------------------------------------------
def _two_channel(fs, t, tones, noise, seed):
    """x, y of a forward orbit holding ``tones`` [(f_hz, amplitude)], plus white noise of
    ``noise`` × the RMS of each channel."""
    x = sum(a * np.cos(2 * np.pi * f * t) for f, a in tones)
    y = sum(a * np.sin(2 * np.pi * f * t) for f, a in tones)
    z = np.vstack([x, y])
    rng = np.random.default_rng(seed)
    return z + noise * np.std(z, axis=1, keepdims=True) * rng.standard_normal(z.shape)


def _with_lines(z, fs, f_sec, tones, fmax):
    from fault_analyzer_node.motion import line_evidence

    sec = poincare_section(z, fs, period_s=1.0 / f_sec)
    ev = line_evidence(z[0], fs, section_hz=f_sec, lines_hz=np.array([f for f, _ in tones]),
                       resolution_hz=0.5, motion_fmax_hz=fmax, noise_samples=z)
    scale = float(np.sqrt(np.sum(np.var(z, axis=1))))
    return (classify_motion(sec.points, scale=scale),
            classify_motion(sec.points, scale=scale, lines=ev), ev)


def test_noisy_period_1_is_period_1_by_its_harmonic_lines_over_a_white_floor():
    """3 % white noise puts the return residual at ~6 % of the RMS (not period-1 by return),
    but the lines are all harmonics of f_sec and the floor between them is white."""
    fs, f_sec = 5000.0, 20.0
    t = np.arange(int(4 * fs)) / fs
    tones = [(20.0, 1.0), (40.0, 0.3), (60.0, 0.1)]
    z = _two_channel(fs, t, tones, 0.03, seed=4)
    old, new, ev = _with_lines(z, fs, f_sec, tones, fmax=400.0)
    assert old.label != "period-1"
    assert ev.white_floor and ev.harmonic(1)
    assert new.label == "period-1"


def test_a_strong_line_off_the_harmonics_rules_the_period_out():
    """A second frequency whose section wobble stays below period_tol (0.4 % of the orbit) is
    a torus when its line is strong: quasi-periodic, not period-1."""
    fs, f_sec = 5000.0, 20.0
    t = np.arange(int(4 * fs)) / fs
    tones = [(20.0, 1.0), (20.0 * 401 / 130, 0.004)]
    z = _two_channel(fs, t, tones, 0.0, seed=0)
    old, new, ev = _with_lines(z, fs, f_sec, tones, fmax=400.0)
    assert old.label == "period-1"
    assert ev.harmonic(1) is False
    assert new.label == "quasi-periodic"


def test_a_broadband_floor_is_not_white():
    """Broadband motion below 400 Hz (filtered noise) raises the motion band's floor 10×
    over the white floor above it: no period from the lines."""
    from scipy.signal import butter, sosfilt

    from fault_analyzer_node.motion import LineEvidence, line_evidence

    fs = 5000.0
    t = np.arange(int(4 * fs)) / fs
    rng = np.random.default_rng(9)
    band = sosfilt(butter(4, 400.0, fs=fs, output="sos"), rng.standard_normal(t.size))
    x = np.cos(2 * np.pi * 20.0 * t) + 0.3 * band + 0.01 * rng.standard_normal(t.size)
    ev = line_evidence(x, fs, section_hz=20.0, lines_hz=np.array([20.0]), resolution_hz=0.5,
                       motion_fmax_hz=400.0)
    assert ev.floor_ratio is not None and ev.floor_ratio > 5 and not ev.white_floor
    # no band above the motion band: no floor evidence
    assert line_evidence(x, fs, section_hz=20.0, lines_hz=np.array([20.0]), resolution_hz=0.5,
                         motion_fmax_hz=2400.0).floor_ratio is None
    # a period whose harmonics lie closer than 4 bins is not judged by lines
    ev = LineEvidence(20.0, 0.5, (20.0, 30.0), 1.0)
    assert ev.harmonic(1) is False and ev.harmonic(2) is True and ev.harmonic(16) is None


def test_noisy_period_2_by_its_lines_only_on_a_coarse_enough_grid():
    """A period-2 orbit (lines at f/2 multiples) under 4 % noise: period-2 from the lines when
    f_sec/2 spans ≥ 20 bins (40 Hz at 0.5 Hz bins); at f_sec = 20 Hz (f_sec/2 = 20 bins is
    still enough) and at 15 Hz (15 bins) the lines alone do not decide."""
    fs = 5000.0
    t = np.arange(int(4 * fs)) / fs
    for f_sec, want in ((40.0, "period-2"), (20.0, "period-2"), (15.0, None)):
        tones = [(f_sec, 1.0), (f_sec / 2, 0.4), (1.5 * f_sec, 0.2)]
        z = _two_channel(fs, t, tones, 0.04, seed=2)
        old, new, ev = _with_lines(z, fs, f_sec, tones, fmax=400.0)
        assert old.label != "period-2" and ev.white_floor
        if want:
            assert new.label == want
        else:
            assert new.label != "period-2"


def test_a_whirl_within_a_bin_of_half_x_drifts_and_is_no_period_2():
    """A whirl at 0.4978 X (the gas rotor's, 0.45 Hz from X/2 at 206 Hz, under a 0.5 Hz bin)
    with 4 % noise: every line is on the X/2 grid over a white floor, but the residue
    classes mod 2 move between blocks of the window far beyond the noise: not period-2.
    The noise estimate from the band above the motion band is the injected one."""
    fs, f_sec = 5000.0, 206.0
    t = np.arange(int(4 * fs)) / fs
    tones = [(f_sec, 1.0), (0.4978 * f_sec, 0.5)]
    z = _two_channel(fs, t, tones, 0.04, seed=3)
    _, new, ev = _with_lines(z, fs, f_sec, tones, fmax=1500.0)
    assert ev.white_floor and ev.harmonic(2)
    assert new.label == "quasi-periodic" and new.indicators["block_drift"] > 0.1
    clean = _two_channel(fs, t, tones, 0.0, seed=3)
    want = np.sum((0.04 * np.std(clean, axis=1)) ** 2)
    assert ev.noise_var == pytest.approx(want, rel=0.1)

