"""fault_analyzer_node.stationarity: a window spanning a change of operating state."""

from __future__ import annotations

import dataclasses

import numpy as np

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.stationarity import nonstationary_reason
from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.bearings import load_preset

FS = 5000.0


def _record(change: dict | None):
    """4 s at 1500 rpm from the JIS 6306 rotor with inner-race waviness; ``change`` applied
    at run time (the model continues) after 2 s."""
    rotor = BallBearingRotor(SimParams.from_preset("jis6306", eccentricity_m=0.0,
                                                   inner_waviness_pmax_m=1e-6,
                                                   shaft_speed_hz=25.0), sample_rate_hz=FS)
    rotor.advance(int(FS))  # transient
    a = rotor.advance(int(2 * FS))
    if change:
        rotor.update(**change)
    b = rotor.advance(int(2 * FS))
    disp_a, _, shaft_a = chunk_to_records(a)
    disp_b, _, shaft_b = chunk_to_records(b)
    disp = dataclasses.replace(disp_a, samples=np.concatenate([disp_a.samples, disp_b.samples],
                                                              axis=1))
    kp = np.concatenate([shaft_a.keyphasor_ns, shaft_b.keyphasor_ns])
    return disp, dataclasses.replace(shaft_a, keyphasor_ns=kp, interval_s=4.0)


def test_a_fault_injected_mid_window_is_nonstationary_without_verdict():
    """The demo's changeover: inner-race waviness, then a 50 µm unbalance added at run time.
    The window holding both is reported nonstationary (not "chaotic") with no fault verdict;
    the same window without the change is diagnosed."""
    bearing = load_preset("jis6306")
    cfg = AnalyzerConfig(window_s=1.0)
    disp, shaft = _record({"eccentricity_m": 50e-6})
    d = analyze(disp, bearing=bearing, shaft=shaft, config=cfg)
    assert d.motion.label == "nonstationary" and d.faults == [] and not d.has_verdict
    assert "nonstationary window" in d.no_verdict
    assert "a strong line near 25 Hz changed by" in d.no_verdict  # the new 1X
    steady, shaft0 = _record(None)
    d0 = analyze(steady, bearing=bearing, shaft=shaft0, config=cfg)
    assert d0.has_verdict and d0.faults[0].type.value == "inner_race_waviness"


def test_speed_change_between_halves_is_nonstationary():
    t = np.arange(20000) / 1000.0
    x = np.sin(2 * np.pi * 20 * t)[None, :]
    kp_steady = np.arange(0.0, 20.0, 1 / 20.0)
    assert nonstationary_reason(x, 1000.0, kp_steady) == ""
    kp = np.concatenate([np.arange(0.0, 10.0, 1 / 20.0), np.arange(10.0, 20.0, 1 / 21.0)])
    why = nonstationary_reason(x, 1000.0, kp)
    assert "shaft speed 20 Hz" in why and "21 Hz" in why
    assert nonstationary_reason(np.zeros((1, 3)), 1000.0) == ""


def _broadband_window(seed: int, step_hz: float = 0.0):
    """2 s at 2 kHz: a VC line (80 Hz, amplitude 1), a 1X line (25 Hz) just above the floor
    and white broadband whose level rises by 3 dB in the second half (a chaotic response's
    broadband need not repeat between halves); keyphasor at 25 Hz, or 25 + ``step_hz`` in
    the second half."""
    fs, half = 2000.0, 2000
    rng = np.random.default_rng(seed)
    t = np.arange(2 * half) / fs
    sigma = np.where(t < 1.0, 1.0, 10 ** (3 / 20))
    x = np.sin(2 * np.pi * 80 * t) + 0.08 * np.sin(2 * np.pi * 25 * t)
    x = x + sigma * rng.standard_normal(t.size)
    kp = np.concatenate([np.arange(0.0, 1.0, 1 / 25.0), np.arange(1.0, 2.0, 1 / (25 + step_hz))])
    return x[None, :], fs, kp, np.array([25.0, 80.0])


def test_a_line_near_the_floor_under_changing_broadband_is_stationary():
    """A 1X within a few dB of the local floor moves by the noise (here by up to ~10 dB
    between halves); under broadband whose level differs between halves it is no change of
    operating state. A speed step of the same window still is."""
    for seed in range(8):
        x, fs, kp, lines = _broadband_window(seed)
        assert nonstationary_reason(x, fs, kp, lines_hz=lines) == "", seed
    x, fs, kp, lines = _broadband_window(0, step_hz=1.0)
    assert "shaft speed 25 Hz" in nonstationary_reason(x, fs, kp, lines_hz=lines)
