"""fault_analyzer_node.position: the journals' sink along the load (excessive clearance)."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.clearance import hertz_deflection_m
from fault_analyzer_node.position import (
    ChannelStatics,
    channel_statics,
    shift_from_baseline,
    shift_from_nominal,
    static_sink_m,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError, SignalError

JIS = load_preset("jis6306")
W = 196.7  # N, the default rotor's weight share per bearing (docs/model.md §2.4)


def test_sink_at_a_ball_under_the_journal_is_gap_plus_hertz_deflection():
    """With one cage angle (a ball at the bottom) the sink is γ + δ(W) of
    clearance.hertz_deflection_m, and it balances the load: Σ Kb (r cos θ_j − γ)^1.5 cos θ_j
    = W, checked here by summing the ball forces; the extra gap sinks the journal by at
    least itself (fewer balls carry the load)."""
    c = np.cos(2 * np.pi * np.arange(JIS.n_balls) / JIS.n_balls)
    for gap in (5e-6, 20e-6, 60e-6):
        bottom = gap + hertz_deflection_m(W, gap, JIS)
        sink = static_sink_m(W, gap, JIS, n_angles=1)
        assert sink == pytest.approx(bottom, rel=1e-9)
        force = JIS.hertz_constant_n_per_m1_5 * np.sum(np.maximum(sink * c - gap, 0.0) ** 1.5 * c)
        assert force == pytest.approx(W, rel=1e-9)
    assert static_sink_m(W, 40e-6, JIS) - static_sink_m(W, 20e-6, JIS) > 20e-6
    assert static_sink_m(0.0, 20e-6, JIS) == 20e-6
    seven = load_preset("jis6306", n_balls=7)  # odd ball count: the bracket still holds
    assert static_sink_m(W, 25e-6, seven) > 25e-6
    with pytest.raises(ParameterError, match="load_n"):
        static_sink_m(-1.0, 20e-6, JIS)


def test_forward_model_is_the_simulated_healthy_machine():
    """The nominal machine's mean journal position (JIS 6306 rotor, 1200 rpm, γ0 = 12 µm,
    simulated) is the cage-angle mean of the static solve to 0.2 µm; a gap of 30 µm sinks it
    by more than the extra 18 µm."""
    from rotor_sim_node.ball_rotor import simulate
    from rotor_sim_node.params import SimParams

    out = {}
    for gap in (12e-6, 30e-6):
        p = SimParams.from_preset("jis6306", radial_gap_m=gap, shaft_speed_hz=20.0,
                                  eccentricity_m=2e-6)
        ch = simulate(p, 1.5, 5000.0, 0.5)
        out[gap] = float(-np.mean(ch.displacement[3]))  # journal_l_y
    assert out[12e-6] == pytest.approx(static_sink_m(W, 12e-6, JIS), abs=0.2e-6)
    assert out[30e-6] - out[12e-6] > 18e-6


def _statics(sink_l: float, sink_r: float, rms: float = 0.5e-6) -> dict[str, ChannelStatics]:
    return {"journal_l_x": ChannelStatics(0.0, rms), "journal_l_y": ChannelStatics(-sink_l, rms),
            "journal_r_x": ChannelStatics(0.0, rms), "journal_r_y": ChannelStatics(-sink_r, rms)}


def test_shift_from_baseline_is_the_extra_sink_over_the_nominal_gap():
    base = _statics(26e-6, 26e-6)
    loose = shift_from_baseline(_statics(48e-6, 46e-6), base, nominal_gap_m=20e-6,
                                dc_min_ratio=3.0)
    assert loose is not None and loose.extra_sink_m == pytest.approx(21e-6)
    assert loose.gap_ratio == pytest.approx(1 + 21 / 20)
    assert "healthy baseline" in loose.text() and "1.05" not in loose.text()
    lifted = shift_from_baseline(_statics(20e-6, 20e-6), base, nominal_gap_m=20e-6,
                                 dc_min_ratio=3.0)
    assert lifted is not None and lifted.gap_ratio < 1.0  # a rotating load lifts it
    # AC-coupled probes (means ~0) carry no position: no shift, not a "nominal" one
    ac = {c: ChannelStatics(1e-9, 0.5e-6) for c in base}
    assert shift_from_baseline(_statics(48e-6, 46e-6), ac, nominal_gap_m=20e-6,
                               dc_min_ratio=3.0) is None
    assert shift_from_baseline({"disc_y": ChannelStatics(-30e-6, 1e-6)}, base,
                               nominal_gap_m=20e-6, dc_min_ratio=3.0) is None


def test_shift_from_nominal_uses_the_forward_model():
    g0 = 20e-6
    nominal = static_sink_m(W, g0, JIS)
    bearing = load_preset("jis6306", radial_gap_m=g0)
    at_rest = shift_from_nominal(_statics(nominal, nominal), bearing=bearing, load_n=W,
                                 channels=("journal_l_y", "journal_r_y"))
    assert at_rest is not None and at_rest.gap_ratio == pytest.approx(1.0)
    loose = shift_from_nominal(_statics(nominal + 30e-6, nominal + 30e-6), bearing=bearing,
                               load_n=W, channels=("journal_l_y",))
    assert loose is not None and loose.gap_ratio == pytest.approx(2.5)
    assert shift_from_nominal({}, bearing=bearing, load_n=W, channels=("journal_l_y",)) is None


def test_channel_statics_mean_and_rms_and_bad_input():
    rng = np.random.default_rng(3)
    x = np.vstack([-20e-6 + 1e-6 * rng.standard_normal(4000), 2e-6 * rng.standard_normal(4000)])
    st = channel_statics(x, ("a", "b"))
    assert st["a"].mean_m == pytest.approx(-20e-6, abs=0.1e-6)
    assert st["a"].rms_m == pytest.approx(1e-6, rel=0.05)
    assert st["a"].dc_coupled(3.0) and not st["b"].dc_coupled(3.0)
    with pytest.raises(SignalError):
        channel_statics(x, ("a",))
    with pytest.raises(SignalError):
        channel_statics(np.array([[np.nan, 1.0]]), ("a",))
