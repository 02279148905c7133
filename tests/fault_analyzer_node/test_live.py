"""LiveAnalyzer (no ROS): a worker that never dies, truthful status semantics (issue 17).

The stream: JIS 6306 at 25 Hz, 2 kHz, blocks of 0.1 s; 1X (1 µm) dominating the VC line
(0.2 µm), which the analyzer confirms as a fault with confidence 1 (ERROR; unbalance or
excessive clearance, whichever the classification rules name, is not the point here).
Windows of 2.5 s (62 shaft turns), hop 0.5 s; time is injected.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import fault_analyzer_node.live as live_mod
from fault_analyzer_node.analysis import AnalyzerConfig
from fault_analyzer_node.live import LiveAnalyzer
from rotorcm.bearings import load_preset
from rotorcm.health import HealthPolicy, Level
from rotorcm.signals import Quantity, VibrationBlock

JIS = load_preset("jis6306")
FS, F_S, N = 2000.0, 25.0, 200


def _samples(k0: int, n_blocks: int, kind: str = "fault") -> np.ndarray:
    t = (k0 * N + np.arange(n_blocks * N)) / FS
    rng = np.random.default_rng(k0)

    def tones(tt: np.ndarray) -> np.ndarray:
        return (1e-6 * np.cos(2 * np.pi * F_S * tt)
                + 2e-7 * np.cos(2 * np.pi * 3.0846154 * F_S * tt))

    # the second channel lags by 5 samples, continuously across blocks (a per-block roll put
    # a step at every block start: a 10 Hz impulse comb the comb rules read as a ball fault)
    x = np.vstack([tones(t), tones(t - 5 / FS)]) + 1e-9 * rng.standard_normal((2, t.size))
    if kind == "flat":
        x = np.zeros_like(x)
    elif kind == "nan":
        x = np.full_like(x, np.nan)
    return x


def _block(k: int, kind: str = "fault", names=("disc_x", "disc_y")) -> VibrationBlock:
    x = _samples(k, 1, kind)[: len(names)]
    return VibrationBlock(stamp_ns=int(k * N / FS * 1e9), frame_id="disc",
                          quantity=Quantity.DISPLACEMENT, unit="m", sample_rate_hz=FS,
                          first_sample_index=k * N, channel_names=names, samples=x)


def _confirmed(st) -> bool:
    """A current confirmed fault: ERROR ``<fault> confirmed (confidence c)``, not marked."""
    return (st.level is Level.ERROR and re.fullmatch(r"\w+ confirmed \(confidence [\d.]+\)",
                                                     st.message) is not None)


def _live(**kw) -> LiveAnalyzer:
    args = {"bearing": JIS, "window_s": 2.5, "hop_s": 0.5,
            # the confirmation machinery is tested on the rule scores (no calibration map)
            "config": AnalyzerConfig(window_s=2.5, calibration=None), "shaft_speed_hz": F_S,
            "stale_timeout_s": 2.0, "confirm_windows": 1}  # persistence: its own test
    args.update(kw)
    return LiveAnalyzer(**args)


def _feed(live: LiveAnalyzer, ks, kind: str = "fault", t0: float = 0.0):
    """Push blocks ks (received 0.1 s apart from t0) and analyse due windows."""
    outs = []
    for i, k in enumerate(ks):
        live.push_block(_block(k, kind), t0 + 0.1 * i)
        if live.ready():
            outs.append(live.run_step())
    return outs, t0 + 0.1 * len(ks)


def test_no_data_yet_is_stale_and_collecting_is_stale_not_ok():
    live = _live()
    assert live.status(0.0).level is Level.STALE
    assert "no input received yet" in live.status(0.0).message
    _feed(live, range(10))
    st = live.status(1.0)
    assert st.level is Level.STALE and st.message.startswith("collecting the first window")


def test_confirmed_fault_then_error_status():
    live = _live()
    outs, t = _feed(live, range(30))
    assert outs and all(not o.error for o in outs)
    st = live.status(t)
    assert _confirmed(st)
    assert outs[-1].result.outputs == ("spectrum", "envelope", "poincare", "report")


def test_a_fault_is_confirmed_only_after_it_held_in_confirm_windows_windows():
    """confirm_windows = 3: the first two confirmed windows give WARN "awaiting confirmation
    (k of 3 windows)", the third ERROR; a gap restarts the window and the count."""
    live = _live(confirm_windows=3)
    levels = []
    t = 0.0
    for k in range(60):
        live.push_block(_block(k, "fault"), t)
        t += 0.1
        if live.ready() and live.run_step().result is not None:
            levels.append(live.status(t))
    assert len(levels) >= 4
    assert [s.level for s in levels[:2]] == [Level.WARN, Level.WARN]
    assert "awaiting confirmation (1 of 3 windows)" in levels[0].message
    assert "suspected" in levels[1].message and "(2 of 3 windows)" in levels[1].message
    assert _confirmed(levels[2]) and _confirmed(levels[-1])
    live.push_block(_block(200, "fault"), t)  # a gap: the window and the count restart
    outs, t = _feed(live, range(201, 230), t0=t + 0.1)
    assert any(o.result is not None for o in outs)
    st = live.status(t)
    assert st.level is Level.WARN and "awaiting confirmation" in st.message


def test_worker_survives_an_empty_channel_window_and_recovers():
    """A window of zero channels made analyze() raise a bare ValueError (argmax of an empty
    sequence), which killed the node's analysis thread. Now run_step returns the failure,
    the status is ERROR "analysis failed: …", and the next valid window recovers."""
    live = _live()
    for k in range(30):  # the old push path (push_block refuses such blocks now)
        live.buffer.push(_block(k, names=()))
        live.last_input_s = 0.1 * k
    out = live.run_step()
    assert out.result is None and "holds no data" in out.error
    st = live.status(3.0)
    assert st.level is Level.ERROR and st.message.startswith("analysis failed:")
    outs, t = _feed(live, range(30, 60), t0=3.0)  # a format change restarts the window
    assert outs and not outs[-1].error and live.failure == ""
    assert _confirmed(live.status(t))


def test_unexpected_exception_is_reported_once_with_trace(monkeypatch):
    """Any bug inside the analysis (here an IndexError) is caught, its traceback handed out
    once per type, and the status names it; the next window is analysed again."""
    live = _live()
    real = live_mod.analyze
    calls = {"n": 0}

    def flaky(*a, **kw):
        calls["n"] += 1
        if calls["n"] <= 2:
            raise IndexError("index 0 is out of bounds")
        return real(*a, **kw)

    monkeypatch.setattr(live_mod, "analyze", flaky)
    outs, t = _feed(live, range(40))
    assert outs[0].error == "IndexError: index 0 is out of bounds" and "Traceback" in outs[0].trace
    assert outs[1].error and outs[1].trace == ""  # logged once
    assert live.failures == 2 and outs[-1].result is not None
    assert live.status(t).level is Level.ERROR and "analysis failed" not in live.status(t).message


def test_publish_failure_is_an_analysis_failure_not_a_dead_worker():
    live = _live()
    for k in range(30):
        live.push_block(_block(k), 0.1 * k)

    def publish(_):
        raise RuntimeError("publisher gone")

    out = live.run_step(publish)
    assert out.error == "RuntimeError: publisher gone"
    assert live.status(3.0).message == "analysis failed: RuntimeError: publisher gone"


def test_nan_input_longer_than_the_timeout_is_a_sensor_fault_not_the_old_verdict():
    """Confirmed fault, then only NaN blocks for 3 s (> stale_timeout_s 2 s): the old code
    kept "<fault> confirmed"; now ERROR sensor fault, the old verdict only as a
    value; when the NaN blocks stop too, STALE."""
    live = _live()
    _, t = _feed(live, range(30))
    _, t = _feed(live, range(30, 60), kind="nan", t0=t)
    st = live.status(t)
    assert st.level is Level.ERROR and st.message.startswith("sensor fault: non-finite samples")
    assert "last valid input 3.1 s ago" in st.message
    assert " confirmed (confidence 1.00)" in dict(st.values)["previous verdict"]
    assert live.status(t + 2.5).level is Level.STALE


def test_dead_sensor_is_a_sensor_fault_live_not_healthy_period_1():
    live = _live()
    outs, t = _feed(live, range(30), kind="flat")
    d = outs[-1].result.diagnosis
    assert not d.has_verdict and not d.healthy and d.motion.label == "unknown"
    assert outs[-1].result.outputs == ()  # nothing analysed: nothing published
    st = live.status(t)
    assert st.level is Level.ERROR and "flat line" in st.message and "healthy" not in st.message


def test_gap_restart_keeps_the_verdict_marked_previous_until_a_new_one():
    """After a sample-index gap the window restarts: the confirmed fault keeps its level,
    marked as previous and re-evaluating; a new window gives a current verdict again."""
    live = _live()
    _, t = _feed(live, range(30))
    _, t = _feed(live, range(40, 50), t0=t)  # gap of 10 blocks, 1 s buffered since
    st = live.status(t)
    assert st.level is Level.ERROR and "previous verdict; re-evaluating" in st.message
    assert "sample-index gap" in st.message
    assert dict(st.values)["verdict"].startswith("previous")
    _, t = _feed(live, range(50, 70), t0=t)
    st = live.status(t)
    assert _confirmed(st)


def test_looping_bag_marks_the_verdict_as_before_the_restart():
    live = _live()
    _, t = _feed(live, range(30))
    _, t = _feed(live, range(0, 5), t0=t)  # the bag starts again: stamps go backwards
    assert "stamp went backwards" in live.status(t).message


def test_setting_a_parameter_to_its_value_does_not_restart_the_window():
    """``window_s=4.0`` again (the node rebuilds the analyzer from the same values): the
    same analyzer is kept, its verdict current; a threshold change is applied in place."""
    live = _live()
    _, t = _feed(live, range(30))
    same = live.adopt(_live())
    assert same is live and _confirmed(live.status(t))
    kept = live.adopt(_live(policy=HealthPolicy(0.3, 0.99), stale_timeout_s=3.0))
    assert kept is live and live.stale_timeout_s == 3.0
    assert live.status(t).level is Level.ERROR  # confidence 1.00 >= 0.99


def test_changed_analysis_restarts_but_keeps_the_alarm_marked_re_evaluating():
    live = _live()
    _, t = _feed(live, range(30))
    new = live.adopt(_live(window_s=3.0, config=AnalyzerConfig(window_s=3.0, calibration=None)))
    assert new is not live
    st = new.status(t)
    assert st.level is Level.ERROR and "re-evaluating: analysis parameters changed" in st.message
    _, t = _feed(new, range(30, 70), t0=t)
    assert _confirmed(new.status(t))


def test_short_window_gives_no_verdict_and_no_fault_report():
    """A 1 s window holds 25 shaft turns (< 50): WARN "no fault verdict", no fault report
    published (its empty hypothesis list would read healthy)."""
    live = _live(window_s=1.0, config=AnalyzerConfig(window_s=1.0, calibration=None))
    outs, t = _feed(live, range(15))
    r = outs[-1].result
    assert r.outputs == ("spectrum", "envelope", "poincare") and not r.diagnosis.has_verdict
    st = live.status(t)
    assert st.level is Level.WARN and "25.0 shaft turns" in st.message
    assert "ISO 20816 zone" in dict(st.values)  # levels hold without a verdict (issue 19)


@pytest.mark.parametrize("speed", [0.0])
def test_no_shaft_speed_is_an_analysis_failure_status(speed):
    live = _live(shaft_speed_hz=speed)
    outs, t = _feed(live, range(30))
    assert outs[-1].error.startswith("no shaft speed")
    assert live.status(t).level is Level.ERROR


def test_push_rejects_blocks_the_window_cannot_hold():
    """A block of 1e-300 Hz raised OverflowError out of the buffer (not a RotorcmError)."""
    from rotorcm.errors import SignalError

    live = _live()
    odd = VibrationBlock(stamp_ns=0, frame_id="", quantity=Quantity.DISPLACEMENT, unit="m",
                         sample_rate_hz=1e-300, first_sample_index=0, channel_names=("x",),
                         samples=np.ones((1, 5)))
    with pytest.raises(SignalError, match="sample_rate_hz"):
        live.push_block(odd, 0.0)
    with pytest.raises(SignalError, match="no data"):
        live.push_block(_block(0, names=()), 0.0)
    assert live.blocks_received == 0 and live.last_input_s is None


def test_warn_error_and_confirmation_read_the_calibrated_confidence():
    """issue 15 item 5 (h6): the status levels and the confirm_windows count use the reported
    (calibrated) confidence, not the rule score: the same stream, whose top hypothesis
    scores 1, is confirmed under a map to 0.8 and stays WARN "suspected" under a map to 0.5
    (below confirm_confidence 0.6)."""
    from fault_analyzer_node.calibration import ConfidenceCalibration, ConfidenceMaps

    def run(level: float):
        cal = ConfidenceMaps(ConfidenceCalibration((0.0, 1.0), (level, level)))
        live = _live(config=AnalyzerConfig(window_s=2.5, calibration=cal), confirm_windows=2)
        _, t = _feed(live, range(40))
        return live.status(t)

    high, low = run(0.8), run(0.5)
    assert _confirmed(high) and "(confidence 0.80)" in high.message
    assert low.level is Level.WARN and "suspected (confidence 0.50)" in low.message
