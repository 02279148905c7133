"""Keyphasor instants with lost revolutions (a dropped best-effort ShaftReference)."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.keyphasor import fill_keyphasor_gaps, shaft_speed_from_keyphasors
from rotorcm.bearings import load_preset
from rotorcm.errors import SignalError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

F_S = 16.6666666667  # shaft speed (Hz)


def _train(n: int, t0: float = 0.013) -> np.ndarray:
    return t0 + np.arange(n) / F_S


def test_complete_train_is_unchanged():
    kp = _train(50)
    assert np.array_equal(fill_keyphasor_gaps(kp), kp)
    assert shaft_speed_from_keyphasors(kp) == pytest.approx(F_S, rel=1e-12)


def test_lost_revolutions_are_restored():
    full = _train(100)
    holed = np.delete(full, [7, 40, 41, 42, 98])  # one, three and one lost (not the ends)
    filled = fill_keyphasor_gaps(holed)
    np.testing.assert_allclose(filled, full, rtol=0, atol=1e-12)
    assert shaft_speed_from_keyphasors(holed) == pytest.approx(F_S, rel=1e-12)
    # the naive mean interval counts 94 intervals over 99 turns: 5 % slow
    assert 1.0 / np.mean(np.diff(holed)) == pytest.approx(F_S * 94 / 99, rel=1e-9)


def test_run_up_with_a_hole_keeps_one_instant_per_turn():
    """Speed rising 20 % over the record: the turn count of each interval stays right."""
    phase = np.arange(120, dtype=float)  # turns; t(φ) for f = f0 (1 + 0.2 t / T)
    f0, rate = 15.0, 15.0 * 0.2 / 7.0
    t = (-f0 + np.sqrt(f0**2 + 2 * rate * phase)) / rate
    filled = fill_keyphasor_gaps(np.delete(t, [30, 31, 80]))
    assert filled.size == t.size
    # constant speed assumed inside a hole: within 0.5 % of a turn
    np.testing.assert_allclose(filled, t, rtol=0, atol=0.005 / f0)


@pytest.mark.parametrize("bad", [[0.1], [0.1, np.nan, 0.3], [0.1, 0.3, 0.2], [0.1, 0.1, 0.2]])
def test_bad_instants_are_a_clear_error(bad):
    with pytest.raises(SignalError, match="keyphasor"):
        fill_keyphasor_gaps(np.array(bad))


def test_analysis_speed_is_right_with_a_lost_shaft_message():
    """analyze(): a hole in the keyphasors leaves the shaft speed and the diagnosis unchanged."""
    fs, dur = 5000.0, 6.0
    t = np.arange(int(fs * dur)) / fs
    x = np.vstack([np.cos(2 * np.pi * F_S * t), np.sin(2 * np.pi * F_S * t)]) * 1e-5
    block = VibrationBlock(stamp_ns=0, frame_id="rotor", quantity=Quantity.DISPLACEMENT,
                           unit="m", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("x", "y"), samples=x)
    kp_ns = np.round(_train(int(dur * F_S) - 1) * 1e9).astype(np.int64)

    def run(kp):
        ref = ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=kp,
                             first_revolution_index=0, shaft_speed_hz=0.0, shaft_angle_rad=0.0,
                             interval_s=dur)
        return analyze(block, bearing=load_preset("jis6306"), shaft=ref,
                       config=AnalyzerConfig(window_s=dur))

    full, holed = run(kp_ns), run(np.delete(kp_ns, np.s_[30:33]))
    assert holed.shaft_hz == pytest.approx(F_S, rel=1e-6)
    assert holed.shaft_hz == pytest.approx(full.shaft_hz, rel=1e-9)
    assert [h.type for h in holed.faults] == [h.type for h in full.faults]
    assert holed.motion.label == full.motion.label == "period-1"
