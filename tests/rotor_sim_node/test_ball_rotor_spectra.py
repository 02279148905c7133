"""Spectral signatures of the ball-bearing rotor (docs/model.md §4.2, §8 checks 14–19, issue tests
4–7).

Expected lines are computed from the bearing geometry (``BearingGeometry.frequencies``), never
hard-coded from a run: f_vc = Nb·FTF, BPFI, BSF, and the inner-race family |q f_vc − n N f_s|.
Records hold 100 shaft revolutions (Hann window, bin 0.01 f_s, docs/model.md §5) after a 1 s
transient. Amplitude thresholds are relative to the largest line of the same record.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, hilbert, sosfiltfilt

from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.params import SimParams

RPM = 1000.0
FS_SHAFT = RPM / 60.0
N_REV = 100


def _spectrum(x, fs):
    x = x - x.mean()
    amp = np.abs(np.fft.rfft(x * np.hanning(x.size))) * 4.0 / x.size
    return np.fft.rfftfreq(x.size, 1.0 / fs), amp


def _line(f, amp, f0, bins=2):
    """Largest amplitude within ±bins of f0."""
    i = int(np.argmin(np.abs(f - f0)))
    return float(amp[max(i - bins, 0):i + bins + 1].max())


def _peaks(f, amp, rel=0.01):
    """Frequencies of local maxima above rel × the largest line (f > 0)."""
    thr = rel * amp[1:].max()
    i = np.nonzero((amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:]) & (amp[1:-1] > thr))[0] + 1
    return f[i], amp[i]


def _run(shaft_hz=FS_SHAFT, **kw):
    prm = SimParams.from_preset("jis6306", shaft_speed_hz=shaft_hz, **kw)
    fs = 128 * shaft_hz
    chunk = simulate(prm, N_REV / shaft_hz, fs, discard_s=1.0)
    return prm, chunk, fs


def _vc_family(prm, fmax):
    fvc = prm.bearing.frequencies(prm.speed.shaft_speed_hz).vc_hz
    return fvc * np.arange(1, int(fmax / fvc) + 1)


def _near(freqs, targets, tol):
    return np.array([np.min(np.abs(targets - x)) <= tol for x in freqs])


@pytest.fixture(scope="module")
def healthy_1000():
    return _run(eccentricity_m=0.0)


def test_healthy_dominant_line_is_fvc_and_section_is_a_point():
    """Issue test 4 / check 14: balanced, healthy, γ0 = 20 μm at 1500 rpm: dominant line of x_d
    at f_vc within 0.5 %, harmonics 2 f_vc and 3 f_vc present, only k·f_vc lines; the section
    sampled every T_vc (dense output) converges to a point."""
    prm, c, fs = _run(shaft_hz=25.0, eccentricity_m=0.0)
    f, amp = _spectrum(c.channel("disc_x"), fs)
    fvc = prm.bearing.frequencies(25.0).vc_hz
    f_dom = f[1 + np.argmax(amp[1:])]
    assert abs(f_dom - fvc) < 0.005 * fvc
    for k in (2, 3):
        assert _line(f, amp, k * fvc) > 0.01 * amp.max()
    pf, _ = _peaks(f, amp, rel=0.002)
    assert np.all(_near(pf, _vc_family(prm, f[-1]), 2.5 * (f[1] - f[0])))
    sec = c.vc_states[-100:, 0]
    assert len(sec) == 100
    assert np.ptp(sec) < 1e-5 * np.ptp(c.channel("disc_x"))


def test_healthy_1000rpm_only_vc_harmonics(healthy_1000):
    """docs/model.md §8 check 14 at the prototype speed: lines only at k·f_vc (k = 1, 2, 3, …)."""
    prm, c, fs = healthy_1000
    for ch in ("disc_x", "disc_y"):
        f, amp = _spectrum(c.channel(ch), fs)
        pf, _ = _peaks(f, amp, rel=0.002)
        assert np.all(_near(pf, _vc_family(prm, f[-1]), 2.5 * (f[1] - f[0]))), (ch, pf / FS_SHAFT)
        assert _line(f, amp, _vc_family(prm, 100)[0]) > 0.05 * amp.max()


@pytest.mark.parametrize(("order", "dominant", "family"), [
    (9, ("bpfi", +1), [(1, 1), (2, 1), (0, 1), (3, 1)]),
    (7, ("bpfi", -1), [(1, 1), (2, 1), (3, 1), (4, 1), (0, 1)]),
])
def test_inner_race_waviness_lines(order, dominant, family):
    """Issue test 5 / checks 16–17: inner waviness N = 9 (7): strongest non-VC line at
    BPFI + f_s (BPFI − f_s); further members |q f_vc − n N f_s| of docs/model.md §4.2 present."""
    prm, c, fs = _run(eccentricity_m=0.0, inner_waviness_pmax_m=1e-6, inner_waviness_order=order)
    fr = prm.bearing.frequencies(FS_SHAFT)
    f, amp = _spectrum(c.channel("disc_x"), fs)
    fy, ampy = _spectrum(c.channel("disc_y"), fs)
    tol = 2.5 * (f[1] - f[0])
    vc = _vc_family(prm, f[-1])
    pf, pa = _peaks(f, amp, rel=0.005)
    non_vc = ~_near(pf, vc, tol)
    f_top = pf[non_vc][np.argmax(pa[non_vc])]
    want = fr.bpfi_hz + dominant[1] * FS_SHAFT
    assert abs(f_top - want) < tol, (f_top / FS_SHAFT, want / FS_SHAFT)
    for q, n in family:
        line = abs(q * fr.vc_hz - n * order * FS_SHAFT)
        assert max(_line(f, amp, line) / amp.max(), _line(fy, ampy, line) / ampy.max()) > 0.01, \
            (q, n, line / FS_SHAFT)


@pytest.mark.parametrize("order", [7, 10])
def test_outer_race_waviness_adds_no_lines(order, healthy_1000):
    """Issue test 5 / check 15: outer-race waviness (stationary) → still only k·f_vc lines,
    amplitudes changed vs the healthy bearing."""
    prm, c, fs = _run(eccentricity_m=0.0, outer_waviness_pmax_m=1e-6, outer_waviness_order=order)
    _, c0, _ = healthy_1000
    f, amp = _spectrum(c.channel("disc_y"), fs)
    pf, _ = _peaks(f, amp, rel=0.002)
    assert np.all(_near(pf, _vc_family(prm, f[-1]), 2.5 * (f[1] - f[0]))), pf / FS_SHAFT
    f0, amp0 = _spectrum(c0.channel("disc_y"), fs)
    fvc = _vc_family(prm, 100)[0]
    assert abs(_line(f, amp, fvc) / _line(f0, amp0, fvc) - 1.0) > 0.2


def test_ball_waviness_even_order_lines():
    """Issue test 5 / check 19: one wavy ball, N = 2 (even): lines at N·BSF ± FTF."""
    prm, c, fs = _run(eccentricity_m=0.0, ball_waviness_pmax_m=1e-6, ball_waviness_order=2)
    fr = prm.bearing.frequencies(FS_SHAFT)
    f, amp = _spectrum(c.channel("disc_y"), fs)
    for line in (2 * fr.bsf_hz - fr.ftf_hz, 2 * fr.bsf_hz + fr.ftf_hz):
        assert _line(f, amp, line) > 0.1 * amp.max(), line / FS_SHAFT


def test_odd_ball_waviness_is_radially_invisible(healthy_1000):
    """Check 19: with the two-point ball contact an odd order cancels: same motion as healthy."""
    _, c, _ = _run(eccentricity_m=0.0, ball_waviness_pmax_m=1e-6, ball_waviness_order=3)
    _, c0, _ = healthy_1000
    np.testing.assert_array_equal(c.displacement, c0.displacement)


def _envelope(a, fs):
    sos = butter(4, [500.0, 4000.0], btype="band", fs=fs, output="sos")
    env = np.abs(hilbert(sosfiltfilt(sos, a)))
    return _spectrum(env, fs)


@pytest.fixture(scope="module")
def spall_runs():
    out = {}
    for name, kw in (("healthy", {}), ("outer", dict(outer_spall_depth_m=3e-6)),
                     ("inner", dict(inner_spall_depth_m=3e-6))):
        prm = SimParams.from_preset("jis6306", eccentricity_m=0.0, **kw)
        c = simulate(prm, 2.0, 10000.0, discard_s=0.5, with_acceleration=True)
        out[name] = _envelope(c.acceleration[3], 10000.0)
    return prm.bearing.frequencies(FS_SHAFT), out


def test_outer_spall_impacts_at_bpfo(spall_runs):
    """Issue test 6: an outer-race spall in the load zone → periodic impacts: the envelope of
    the journal acceleration peaks at BPFO, ≥ 10× the healthy bearing's line there."""
    fr, runs = spall_runs
    f, amp = runs["outer"]
    _, amp0 = runs["healthy"]
    band = (f > 5.0) & (f < 300.0)
    assert abs(f[band][np.argmax(amp[band])] - fr.bpfo_hz) < 1.0
    assert _line(f, amp, fr.bpfo_hz) > 10 * _line(f, amp0, fr.bpfo_hz)


def test_inner_spall_impacts_at_bpfi_modulated_at_1x(spall_runs):
    """Issue test 6: an inner-race spall → envelope lines at BPFI with ±1X sidebands and a 1X
    line (the spall passes the load zone once per revolution)."""
    fr, runs = spall_runs
    f, amp = runs["inner"]
    _, amp0 = runs["healthy"]
    for line in (fr.bpfi_hz, fr.bpfi_hz - FS_SHAFT, fr.bpfi_hz + FS_SHAFT, FS_SHAFT):
        assert _line(f, amp, line) > 10 * _line(f, amp0, line), line
    assert _line(f, amp, FS_SHAFT) > 0.3 * amp[(f > 5) & (f < 300)].max()


def test_clearance_moves_dominant_line_towards_1x():
    """Issue test 7 / check 22 (docs/model.md §4.3): with unbalance (e = 50 μm, 1500 rpm) the 1X
    line of x_d grows with the clearance, and between γ0 = 20 and 40 μm the dominant line moves from
    f_vc to 1X. (Below ≈ 10 μm the VC excitation itself nearly vanishes, so 1X dominates there as
    well; the monotone 1X growth holds over the whole range.)"""
    a1, avc = [], []
    for gap in (2e-6, 10e-6, 20e-6, 40e-6):
        prm, c, fs = _run(shaft_hz=25.0, eccentricity_m=5e-5, radial_gap_m=gap)
        f, amp = _spectrum(c.channel("disc_x"), fs)
        a1.append(_line(f, amp, 25.0))
        avc.append(_line(f, amp, prm.bearing.frequencies(25.0).vc_hz))
    assert np.all(np.diff(a1) > 0), a1
    assert avc[2] > a1[2] and a1[3] > avc[3], (a1, avc)
