"""AnalyzerRuntime (no ROS): the analyzer node's state and threads on an injected clock.

STALE, the throttled skip warnings and one turn of the diagnostics thread or the analysis
worker are checked by stepping a manual clock and calling the turns directly, as
diagnostic_updater tasks are tested: no node, no spinning, no sleep.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np
import pytest

from fault_analyzer_node.node_params import SPECS
from fault_analyzer_node.runtime import SKIP_LOG_EVERY_S, AnalyzerRuntime, Throttle
from rotorcm.clock import ManualClock
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.health import Level, Status
from rotorcm.messages import encode_block
from rotorcm.paths import repo_root
from rotorcm.ros.testing import wait_for
from rotorcm.signals import Quantity, VibrationBlock

FS, F_S, N = 2000.0, 25.0, 200  # JIS 6306 at 25 Hz, blocks of 0.1 s
PARAMS = {s.name: s.default for s in SPECS} | {
    "shaft_speed_rpm": 60 * F_S, "window_s": 2.5, "spectrum_segment_s": 2.5, "hop_s": 0.5,
    "stale_timeout_s": 2.0, "confirm_windows": 1}


class Log:
    """Records what the runtime logs."""

    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []

    def info(self, message: str) -> None:
        self.lines.append(("info", message))

    def warning(self, message: str) -> None:
        self.lines.append(("warning", message))

    def error(self, message: str) -> None:
        self.lines.append(("error", message))

    def count(self, part: str) -> int:
        return sum(part in m for _, m in self.lines)


def _chunk(k: int) -> bytes:
    t = (k * N + np.arange(N)) / FS
    x = 1e-6 * np.cos(2 * np.pi * F_S * t) + 2e-7 * np.cos(2 * np.pi * 3.0846154 * F_S * t)
    x = x + 1e-9 * np.random.default_rng(k).standard_normal(N)
    return encode_block(VibrationBlock(
        stamp_ns=int(k * N / FS * 1e9), frame_id="disc", quantity=Quantity.DISPLACEMENT,
        unit="m", sample_rate_hz=FS, first_sample_index=k * N, channel_names=("disc_x", "disc_y"),
        samples=np.vstack([x, np.roll(x, 5)])))


@dataclass
class Rig:
    """A runtime on a manual clock with recording publishers and logger."""

    clock: ManualClock = field(default_factory=lambda: ManualClock(100.0))
    log: Log = field(default_factory=Log)
    results: list = field(default_factory=list)
    statuses: list = field(default_factory=list)

    def runtime(self, params=PARAMS, publish=None) -> AnalyzerRuntime:
        return AnalyzerRuntime(params=params, log=self.log,
                               publish_results=publish or self.results.append,
                               publish_status=publish or self.statuses.append, clock=self.clock)

    def feed(self, rt, ks, dt_s=0.1):
        for k in ks:
            rt.on_chunk(_chunk(k))
            self.clock.advance(dt_s)


@pytest.fixture
def rig():
    return Rig()


@pytest.fixture
def rt(rig):
    runtime = rig.runtime()
    yield runtime
    runtime.close()


def test_stale_by_the_injected_clock(rig, rt):
    """No input: STALE "no input received yet"; collecting: STALE; a verdict; then input
    stops: STALE exactly once the stale timeout has passed on the clock."""
    clock, statuses = rig.clock, rig.statuses
    assert rt.status().level is Level.STALE and "no input received yet" in rt.status().message
    rig.feed(rt, range(10))
    assert "collecting the first window" in rt.status().message
    rig.feed(rt, range(10, 25))
    out = rt.analyse_once()
    assert out is not None and out.result is not None
    assert rt.status().level is not Level.STALE
    clock.advance(2.0 - 0.1)  # the last chunk came 0.1 s ago: now exactly at the timeout
    assert rt.status().level is not Level.STALE
    clock.advance(0.05)
    assert rt.status().level is Level.STALE and "no input for 2.0 s" in rt.status().message
    assert rt.publish_status_once() and statuses[-1].level is Level.STALE


def test_one_worker_turn_publishes_the_window_once(rig, rt):
    results = rig.results
    rig.feed(rt, range(25))
    out = rt.analyse_once()
    assert out.error == "" and len(results) == 1 and results[0] is out.result
    assert results[0].end_ns == int(25 * N / FS * 1e9)
    assert rt.analyse_once().result is None and len(results) == 1  # nothing new is due


def test_bad_input_skipped_with_a_throttled_warning(rig, rt):
    clock, log = rig.clock, rig.log
    for _ in range(3):
        assert rt.on_chunk(b"\x00\x01\x00\x00 not a chunk") is None
        rt.on_shaft(b"junk")
    assert log.count("vibration chunk skipped") == 1 and log.count("shaft reference skipped") == 1
    clock.advance(SKIP_LOG_EVERY_S)
    rt.on_chunk(b"junk")
    assert log.count("vibration chunk skipped") == 2
    assert rt.live.blocks_received == 0


def test_failed_publish_ends_the_status_turn_and_a_failed_analysis_is_logged(rig):
    def broken(_):
        raise RuntimeError("context shut down")

    rt, log = rig.runtime(publish=broken), rig.log
    try:
        assert rt.publish_status_once() is False
        rig.feed(rt, range(25))
        out = rt.analyse_once()
        assert "RuntimeError: context shut down" in out.error
        assert log.count("analysis failed: RuntimeError") == 1
        assert rt.status().message.startswith("analysis failed")
    finally:
        rt.close()


def test_refused_parameters_name_the_parameter():
    with pytest.raises(ParameterError, match="hop_s"):
        AnalyzerRuntime(params=PARAMS | {"hop_s": 3.0}, log=Log(), publish_results=print,
                        publish_status=print, clock=ManualClock())


def test_reconfigure_keeps_the_window_unless_the_analysis_changed(rig, rt):
    rig.feed(rt, range(25))
    rt.analyse_once()
    live = rt.live
    rt.reconfigure({"warn_confidence": 0.4})
    assert rt.live is live and rt.live.policy.warn_confidence == 0.4
    rt.reconfigure({"window_s": 2.0})
    assert rt.live is not live and "re-evaluating" in rt.status().message
    assert rt.params["window_s"] == 2.0


def test_startup_baseline_loads_in_place_and_is_cached():
    """The start-up baseline is loaded during construction; a change that leaves the
    baseline inputs alone reuses it (no background load)."""
    log = Log()
    params = PARAMS | {"baseline_bag": str(repo_root() / "bags" / "healthy"),
                       "shaft_speed_rpm": 0.0}
    rt = AnalyzerRuntime(params=params, log=log, publish_results=print, publish_status=print,
                         clock=ManualClock())
    try:
        base = rt.live.baseline
        assert base is not None and base.shaft_hz == pytest.approx(25.0)
        rt.reconfigure({"hop_s": 1.0})
        assert rt.live.baseline is base and rt.loader.state.state == "idle"
        assert log.count("loading the VC baseline") == 0
    finally:
        rt.close()


def test_threads_start_stop_and_restart():
    """start() runs both threads; stop() returns with both ended and nothing published
    after it; a second start() runs them again (re-activation)."""
    statuses, lock = [], threading.Lock()

    def publish(status):
        with lock:
            statuses.append(status)

    rt = AnalyzerRuntime(params=PARAMS | {"diagnostics_period_s": 0.02}, log=Log(),
                         publish_results=print, publish_status=publish)
    try:
        for _ in range(2):
            rt.start()
            assert rt.running and rt.worker is not None
            n0 = len(statuses)
            assert wait_for(lambda n0=n0: len(statuses) >= n0 + 2, 10.0)
            rt.stop()
            assert not rt.running and rt.worker is None
            n1 = len(statuses)
            assert not wait_for(lambda n1=n1: len(statuses) > n1, 0.1)
    finally:
        rt.close()


def test_throttle_per_key():
    clock = ManualClock()
    th = Throttle(clock)
    assert th.allow("a", 5.0) and not th.allow("a", 5.0) and th.allow("b", 5.0)
    clock.advance(4.9)
    assert not th.allow("a", 5.0)
    clock.advance(0.1)
    assert th.allow("a", 5.0)


# ---------------------------------------------------------------------- fault-size fits (h1)
def _fake_model(fit, mode=None):
    """A forward model in a thread: ``fit`` sizes the job; machine files named good.toml
    load, any other is refused."""
    from fault_analyzer_node.fit_worker import ForwardModel, WorkerMode

    def load(path: str) -> object:
        if not path.endswith("good.toml"):
            raise ParameterError("machine file", path, "a readable TOML file (test)")
        return {"machine": path}

    return ForwardModel(fit=fit, load_machine=load, mode=mode or WorkerMode.THREAD)


def _size_of_top(job):
    from fault_analyzer_node.fit_worker import FitAnswer, FittedFault

    assert job.machine == {"machine": "good.toml"} and job.blocks[0].n_samples > 0
    top = job.diagnosis.faults[0]
    return FitAnswer(faults=(FittedFault(
        type=top.type.value, confidence=top.confidence, misfit=0.5,
        size={"parameter": "eccentricity_m", "value": 3e-5, "low": 2.5e-5, "high": 3.5e-5,
              "unit": "m", "identifiable": True},
        balance={"eccentricity_m": 3e-5, "g_mm_s": 4.7, "grade": "G 6.3", "source": "fit"}),))


FIT_PARAMS = PARAMS | {"machine_file": "good.toml", "fit_every_windows": 1}


def _wait_fit(rt):
    assert wait_for(lambda: not rt._fitter.busy, 10.0)


def test_live_fit_reaches_later_reports_and_diagnostics(rig):
    """fit_every_windows 1: the window's fit runs off the analysis thread; the next
    window's report carries the size with the window it came from, /diagnostics the value
    in µm, the misfit and the balance grade; a gap drops it."""
    rt = AnalyzerRuntime(params=FIT_PARAMS, log=rig.log, publish_results=rig.results.append,
                         publish_status=rig.statuses.append, clock=rig.clock,
                         forward_model=_fake_model(_size_of_top))
    try:
        rig.feed(rt, range(25))
        first = rt.analyse_once().result
        top = first.diagnosis.faults[0].type.value
        assert "size" not in rt.report_faults(first)[0]  # its own fit is still running
        _wait_fit(rt)
        rig.feed(rt, range(25, 30))
        second = rt.analyse_once().result
        fault = rt.report_faults(second)[0]
        assert fault["type"] == top and fault["size"]["parameter"] == "eccentricity_m"
        assert fault["size_note"] == (f"fit of the window ending at {first.end_ns * 1e-9:.3f}"
                                      " s, 0.5 s earlier")
        values = dict(rt.status().values)
        assert values["estimated eccentricity (µm)"] == "30 [25, 35]"
        # beside a rotor model's force-balance estimate (same key) the fit's is "fitted"
        st = rt.live.status(rig.clock())
        both = dict(rt.fit_values(Status(st.level, st.message, (
            *st.values, ("estimated eccentricity (µm)", "29.00")))))
        assert both["fitted eccentricity (µm)"] == "30 [25, 35]"
        assert values["fit misfit"] == "0.50"
        assert values["balance quality (ISO 21940-11)"].startswith("G 6.3 (e·Ω = 4.7 mm/s")
        _wait_fit(rt)
        rt.on_chunk(_chunk(40))  # a sample-index gap restarts the window
        assert rt.fits.result is None and "window restarted" in rt.fits.reason
        rig.feed(rt, range(41, 66))
        third = rt.analyse_once().result
        assert "size" not in rt.report_faults(third)[0]  # the old fit is not shown
    finally:
        rt.close()


def test_a_raising_fit_is_a_note_and_the_analysis_goes_on(rig):
    def boom(job):
        raise FloatingPointError("simulation diverged")

    rt = AnalyzerRuntime(params=FIT_PARAMS, log=rig.log, publish_results=rig.results.append,
                         publish_status=rig.statuses.append, clock=rig.clock,
                         forward_model=_fake_model(boom))
    try:
        rig.feed(rt, range(25))
        assert rt.analyse_once().result is not None
        _wait_fit(rt)
        note = "fit failed: FloatingPointError: simulation diverged"
        assert rt.fits.reason == note and rig.log.count(note) == 1
        rig.feed(rt, range(25, 30))
        out = rt.analyse_once()
        assert out.error == "" and out.result is not None
        assert rt.report_faults(out.result)[0]["size_note"] == note
        assert dict(rt.status().values)["fault size"] == note
        with pytest.raises(RotorcmError, match="FloatingPointError: simulation diverged"):
            rt.fit_now()
    finally:
        rt.close()


def test_machine_file_is_checked_when_set(rig):
    model = _fake_model(_size_of_top)
    with pytest.raises(ParameterError, match=r"machine_file.*a readable TOML file"):
        AnalyzerRuntime(params=FIT_PARAMS | {"machine_file": "bad.toml"}, log=rig.log,
                        publish_results=rig.results.append,
                        publish_status=rig.statuses.append, clock=rig.clock,
                        forward_model=model)
    rt = AnalyzerRuntime(params=FIT_PARAMS, log=rig.log, publish_results=rig.results.append,
                         publish_status=rig.statuses.append, clock=rig.clock,
                         forward_model=model)
    try:
        with pytest.raises(ParameterError, match="machine_file"):
            rt.reconfigure({"machine_file": "other.toml", "window_s": 2.0})
        assert rt.params["machine_file"] == "good.toml" and rt.params["window_s"] == 2.5
        rt.reconfigure({"machine_file": ""})
        assert rt.fit_unavailable().startswith("no machine model: machine_file is empty")
        rig.feed(rt, range(25))
        rt.analyse_once()
        with pytest.raises(RotorcmError, match="no machine model"):
            rt.fit_now()
    finally:
        rt.close()


def test_without_a_forward_model_every_fit_is_skipped_with_the_reason(rig, rt):
    from fault_analyzer_node.fit_worker import NO_FORWARD_MODEL

    rig.feed(rt, range(25))
    r = rt.analyse_once().result
    assert rt.report_faults(r)[0]["size_note"] == NO_FORWARD_MODEL
    with pytest.raises(RotorcmError, match="no forward model in this process"):
        rt.fit_now()


def test_fit_now_reasons_before_a_verdict(rig):
    rt = AnalyzerRuntime(params=FIT_PARAMS, log=rig.log, publish_results=rig.results.append,
                         publish_status=rig.statuses.append, clock=rig.clock,
                         forward_model=_fake_model(_size_of_top))
    try:
        with pytest.raises(RotorcmError, match="no window analysed yet"):
            rt.fit_now()
        rig.feed(rt, range(25))
        rt.analyse_once()
        res = rt.fit_now(max_hypotheses=1)
        assert res.ok and res.faults[0].size["value"] == 3e-5
        assert rt.fits.result is res  # the on-demand fit is shown in the reports too
    finally:
        rt.close()


def test_diagnostics_size_is_that_of_the_reports_top_hypothesis(rig):
    """While a fit is shown the FaultReport ranks by confidence x fit weight; /diagnostics
    shows the size of the hypothesis the report lists first (here the well-fitted spall,
    not the badly fitted, more confident unbalance the classifier ranks first), and the
    classifier's first again once that fit is gone."""
    import dataclasses

    from fault_analyzer_node.classify import FaultType, Hypothesis
    from fault_analyzer_node.fit_worker import FitResult, FittedFault

    def size(parameter, value):
        return {"parameter": parameter, "value": value, "low": value * 0.8,
                "high": value * 1.2, "unit": "m", "identifiable": True}

    rt = AnalyzerRuntime(params=FIT_PARAMS | {"fit_every_windows": 0}, log=rig.log,
                         publish_results=rig.results.append,
                         publish_status=rig.statuses.append, clock=rig.clock,
                         forward_model=_fake_model(_size_of_top))
    try:
        rig.feed(rt, range(25))
        r = rt.analyse_once().result
        two = [Hypothesis(FaultType.UNBALANCE, 0.9, 0.5, "1X"),
               Hypothesis(FaultType.INNER_RACE_DEFECT, 0.7, 0.5, "BPFI")]
        r = dataclasses.replace(r, diagnosis=dataclasses.replace(r.diagnosis, faults=two))
        rt.live.latest = r  # the window's verdict: unbalance first, then the spall
        assert rt.fits.accept(FitResult(r.end_ns, rt.fits.generation, (
            FittedFault("unbalance", 0.9, size("eccentricity_m", 3e-5), misfit=3.0,
                        weight=0.011),
            FittedFault("inner_race_defect", 0.7, size("inner_defect_depth_m", 2e-5),
                        misfit=0.8, weight=0.9))))
        report = rt.report_faults(r)
        assert [f["type"] for f in report] == ["inner_race_defect", "unbalance"]
        values = dict(rt.status().values)
        assert values["fitted hypothesis"] == report[0]["type"] == "inner_race_defect"
        assert values["estimated inner_defect_depth (µm)"] == "20 [16, 24]"
        assert values["fit misfit"] == "0.80" and "estimated eccentricity (µm)" not in values
        # the spall fitted well but weighs less than the unbalance's confidence lead: order kept
        rt.fits.accept(FitResult(r.end_ns, rt.fits.generation, (
            FittedFault("unbalance", 0.9, size("eccentricity_m", 3e-5), misfit=0.5,
                        weight=1.0),
            FittedFault("inner_race_defect", 0.7, size("inner_defect_depth_m", 2e-5),
                        misfit=0.8, weight=0.9))))
        assert rt.report_faults(r)[0]["type"] == "unbalance"
        values = dict(rt.status().values)
        assert values["fitted hypothesis"] == "unbalance"
        assert values["estimated eccentricity (µm)"] == "30 [24, 36]"
        rt.fits.reset("analysis parameters changed")
        assert dict(rt.status().values)["fault size"] == "analysis parameters changed"
    finally:
        rt.close()


def test_the_live_analyzer_reports_calibrated_confidences_unless_opted_out():
    """issue 15 item 5 (h6): parameter confidence_calibration (default true) gives the live
    analyzer the shipped confidence map; false, the rules' scores."""
    from fault_analyzer_node.calibration import default_calibration
    from fault_analyzer_node.runtime import build_live

    assert build_live(dict(PARAMS)).config.calibration is default_calibration()
    off = build_live(PARAMS | {"confidence_calibration": False})
    assert off.config.calibration is None
