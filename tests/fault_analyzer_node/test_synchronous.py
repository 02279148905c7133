"""fault_analyzer_node.synchronous: the time-synchronous average and its removal."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.synchronous import (
    MIN_TURNS,
    remove_synchronous,
    shaft_turns,
    synchronous_average,
)
from rotorcm.errors import ParameterError, SignalError

FS = 5000.0


def _record(f_s: float, seconds: float, rng: np.random.Generator):
    """1X and 2X of a shaft at f_s (phase-locked), a non-synchronous line at 3.3 f_s (a bearing
    rate) and noise."""
    t = np.arange(int(seconds * FS)) / FS
    sync = 10.0 * np.cos(2 * np.pi * f_s * t + 0.3) + 3.0 * np.sin(4 * np.pi * f_s * t)
    bearing = 0.2 * np.cos(2 * np.pi * 3.3 * f_s * t)
    noise = 0.05 * rng.standard_normal(t.size)
    return t, sync, bearing, noise


def _amp(x: np.ndarray, f: float) -> float:
    t = np.arange(x.size) / FS
    w = np.hanning(x.size)
    return float(2 * abs(np.sum(w * x * np.exp(-2j * np.pi * f * t))) / w.sum())


def test_removal_takes_the_shaft_lines_and_keeps_a_bearing_rate():
    """1X (10) and 2X (3) go down by > 40 dB; the non-synchronous 3.3X line keeps its
    amplitude to 2 % (it does not repeat per turn, so it averages away from the TSA)."""
    rng = np.random.default_rng(5)
    f_s = 25.0
    _, sync, bearing, noise = _record(f_s, 8.0, rng)
    y = remove_synchronous(sync + bearing + noise, FS, shaft_hz=f_s)
    assert _amp(y, f_s) < 0.01 * 10.0
    assert _amp(y, 2 * f_s) < 0.01 * 3.0
    assert _amp(y, 3.3 * f_s) == pytest.approx(0.2, rel=0.02)


def test_keyphasor_angle_follows_a_speed_change():
    """A run-up from 20 to 22 Hz: with the keyphasor instants the angle follows the speed
    and the synchronous line is removed; assuming a constant speed it is not."""
    rng = np.random.default_rng(6)
    n = int(10.0 * FS)
    t = np.arange(n) / FS
    f = 20.0 + 0.2 * t  # Hz
    phase = 2 * np.pi * (20.0 * t + 0.1 * t * t)
    x = np.cos(phase) + 0.01 * rng.standard_normal(n)
    # keyphasor: instants where the angle passes a whole turn
    turns = 20.0 * t + 0.1 * t * t
    k = np.arange(1, int(turns[-1]))
    kp = (-20.0 + np.sqrt(400.0 + 0.4 * k)) / 0.2
    assert np.allclose(np.interp(kp, t, turns), k, atol=1e-3)
    locked = remove_synchronous(x, FS, shaft_hz=float(f.mean()), keyphasor_s=kp)
    constant = remove_synchronous(x, FS, shaft_hz=float(f.mean()))
    assert np.std(locked) < 0.05 * np.std(x)
    assert np.std(constant) > 0.5 * np.std(x)


def test_short_records_are_returned_unchanged_and_bad_input_is_refused():
    x = np.cos(2 * np.pi * 25.0 * np.arange(int(0.5 * FS)) / FS)  # 12.5 turns
    assert (MIN_TURNS > 12.5) and np.array_equal(remove_synchronous(x, FS, shaft_hz=25.0), x)
    with pytest.raises(SignalError):
        remove_synchronous(np.array([0.0, np.nan, 1.0] * 100), FS, shaft_hz=25.0)
    with pytest.raises(ParameterError, match="shaft_hz"):
        remove_synchronous(x, FS, shaft_hz=0.0)
    with pytest.raises(SignalError, match="increasing"):
        shaft_turns(100, FS, keyphasor_s=np.array([0.1, 0.05, 0.2]))
    with pytest.raises(SignalError, match="speed"):
        shaft_turns(100, FS)


def test_average_of_a_periodic_waveform_is_the_waveform():
    """The TSA of an exactly periodic signal (any shape) is the signal itself."""
    f_s = 20.0
    t = np.arange(int(4.0 * FS)) / FS
    turns = shaft_turns(t.size, FS, shaft_hz=f_s)
    x = np.abs(np.sin(2 * np.pi * f_s * t)) ** 3  # harmonics up to high order
    avg = synchronous_average(x, turns, bins=int(FS / f_s))
    assert np.max(np.abs(avg - x)) < 1e-2 * np.max(x)  # linear interpolation of 250 bins
