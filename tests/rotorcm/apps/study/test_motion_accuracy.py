"""rotorcm.apps.study.motion_accuracy: reference runs, their truth, scoring, a fixed-seed guard."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rotorcm.apps.study.accuracy import Scenario, draw_scenarios
from rotorcm.apps.study.motion_accuracy import (
    MotionOutcome,
    analyzer_windows,
    draw_motion_scenarios,
    reference_run,
    run_motion_scenario,
    summarize_motion,
    truth_of,
)
from rotorcm.apps.study.motion_truth import Truth
from rotorcm.bearings import load_preset


def _scenario(**kw) -> Scenario:
    base = dict(index=0, geometry="jis6306", speed_hz=40.0, gap_m=10e-6, residual_m=0.0,
                faults=(), overrides={}, size_u=1.0, sensors="d", baseline=False,
                journal=False, noise_frac=0.0, seed=1)
    return Scenario(**{**base, **kw})


def test_motion_draw_is_the_diagnosis_draw_with_balanced_machines():
    a, base = draw_motion_scenarios(5, 200), draw_scenarios(5, 200)
    assert a == draw_motion_scenarios(5, 200)
    balanced = [s for s, b in zip(a, base, strict=True) if s != b]
    assert all(s.residual_m == 0.0 and "unbalance" not in s.faults for s in balanced)
    assert 0.2 < len(balanced) / len(a) < 0.4
    for s, b in zip(a, base, strict=True):
        assert dataclasses.replace(s, residual_m=b.residual_m) == b


def test_analyzer_windows_are_the_node_defaults():
    from fault_analyzer_node.node_params import SPECS

    d = {s.name: s.default for s in SPECS}
    assert analyzer_windows() == (d["window_s"], d["spectrum_segment_s"])


@pytest.mark.parametrize(("residual_m", "want"), [(0.0, "period-1"), (5e-6, "quasi-periodic")])
def test_truth_of_a_healthy_bearing(residual_m, want):
    """Balanced rotor on a healthy bearing: the forcing is T_vc-periodic, the once-per-VC
    section is one point (docs/model.md §4.2). A residual unbalance adds f_s, which is
    incommensurate with f_vc within 16 turns (401/130): a torus, no positive exponent, its
    non-synchronous lines all at |a f_s + b f_vc|."""
    sc = _scenario(residual_m=residual_m)
    chunk, lam, lam_min = reference_run(sc, sample_rate_hz=2000.0, duration_s=4.0,
                                        lyapunov_s=4.0)
    assert chunk.n_samples >= 8000 and chunk.keyphasor_states.shape[0] >= 160
    assert lam < 0 < lam_min
    truth = truth_of(chunk, lam, lam_min, load_preset("jis6306").frequencies(40.0).vc_hz)
    assert truth.label == want, truth.reason
    if residual_m:
        assert truth.indicators["line_set_fraction"] > 0.999
        assert truth.indicators["return_residual"] > 1e-2


def test_outcome_scoring_and_summary():
    sc = _scenario()
    qp = Truth("quasi-periodic", "no return")
    outs = [MotionOutcome(sc, qp, ["quasi-periodic"] * 4),
            MotionOutcome(sc, qp, ["quasi-periodic", "chaotic", "chaotic", "chaotic"]),
            MotionOutcome(sc, Truth("period-2", "return"), ["period-2", "period-2"]),
            MotionOutcome(sc, Truth("chaotic", "exponent"), ["unknown", "unknown"]),
            MotionOutcome(sc, error="SimulationError: boom")]
    assert outs[0].agrees and outs[1].agrees and not outs[3].agrees
    assert outs[1].consecutive == (2, 3) and outs[2].consecutive == (1, 1)
    lines, fig = summarize_motion(outs)
    assert fig["n"] == 4 and fig["failed"] == 1
    assert fig["motion_agreement"] == pytest.approx(3 / 4)
    assert fig["consecutive_agreement"] == pytest.approx((3 + 2 + 1 + 1) / (3 + 3 + 1 + 1))
    text = "\n".join(lines)
    assert "quasi-periodic -> chaotic 1" in text and "boom" in text
    row = next(ln for ln in lines if ln.startswith("chaotic"))
    assert row.split()[-1] == "0/1"


def test_failures_are_recorded_not_raised():
    bad = dataclasses.replace(_scenario(), geometry="no-such-geometry")
    out = run_motion_scenario(bad, sample_rate_hz=2000.0, n_windows=2)
    assert out.error and out.truth is None and not out.agrees


#: fixed-seed guard: a draw of the benchmark, at a low sample rate, 200 reference turns and two
#: windows per run
GUARD_SEED, GUARD_N = 20261217, 20


@pytest.mark.slow
@pytest.mark.timeout(1200)  # 90 s on a quiet machine, 250 s at a load of 10 on 2 cores
def test_fixed_seed_motion_agreement():
    outs = [run_motion_scenario(sc, sample_rate_hz=5000.0, n_windows=2, ref_turns=200)
            for sc in draw_motion_scenarios(GUARD_SEED, GUARD_N)]
    lines, fig = summarize_motion(outs)
    print("\n".join(lines))
    # the only failures allowed are the simulator's (its static equilibrium of the 7-ball
    # geometry with a large gap does not converge), recorded, not raised
    assert all("static equilibrium" in o.error for o in outs if o.error)
    assert fig["failed"] <= 2
    assert {o.truth.kind for o in outs if o.truth} >= {"quasi-periodic"}
    # floors below the fresh-seed figures (0.90–0.95, docs/classification.md), not fitted to
    # this seed: 17 of its 19 runs agree (2026-12-17); the analyzer before the line rules
    # agreed on 14 (its two noisy period-2 runs read quasi-periodic)
    assert fig["motion_agreement"] >= 0.8, "\n".join(lines)
    assert fig["consecutive_agreement"] >= 0.9, "\n".join(lines)
    assert np.isfinite(fig["kind_agreement"])
