"""Simulator + analyzer nodes in one in-process graph (issue 6 behaviour).

Each test runs the real nodes faster than real time (``real_time_factor`` 4) at 5 kHz and
waits on wall-clock deadlines for the analyzer's fault report and ``/diagnostics``.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport, VibrationChunk

from fault_analyzer_node.node import FaultAnalyzerNode
from rotor_sim_node.node import RotorSimNode
from rotorcm.health import Level
from rotorcm.messages import encode_block
from rotorcm.paths import repo_root
from rotorcm.ros.diagnostics import level_of
from rotorcm.ros.qos import SENSOR_QOS
from rotorcm.ros.testing import wait_for
from rotorcm.signals import Quantity, VibrationBlock

SIM = [Parameter("sample_rate_hz", value=5000.0), Parameter("chunk_samples", value=500),
       Parameter("real_time_factor", value=4.0)]
ANA = [Parameter("window_s", value=6.0), Parameter("hop_s", value=2.0),
       Parameter("spectrum_segment_s", value=6.0), Parameter("stale_timeout_s", value=2.0),
       Parameter("diagnostics_period_s", value=0.25)]


class Watch:
    """Collects fault reports and diagnostics of one namespace."""

    def __init__(self, node, ns: str = "") -> None:
        self.reports: list[FaultReport] = []
        self.status = []
        self.lock = threading.Lock()
        node.create_subscription(FaultReport, f"{ns}analysis/fault_report", self._rep, 10)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 50)
        self.ns = ns

    def _rep(self, msg) -> None:
        with self.lock:
            self.reports.append(msg)

    def _diag(self, msg) -> None:
        with self.lock:
            self.status.extend(msg.status)

    def top(self, n_last: int = 1) -> list[str]:
        with self.lock:
            return [r.hypotheses[0].fault_type if r.hypotheses else "healthy"
                    for r in self.reports[-n_last:]]

    def count(self) -> int:
        with self.lock:
            return len(self.reports)

    def last_status(self, name_part: str = ""):
        with self.lock:
            match = [s for s in self.status if name_part in s.name]
        return match[-1] if match else None


def _pair(graph, fault: dict, ns: str | None = None, machine: str = "m1", rtf: float = 4.0):
    kw = {"namespace": ns} if ns else {}
    sim = graph.add(RotorSimNode(context=graph.context, parameter_overrides=[
        *SIM, Parameter("machine_id", value=machine), Parameter("real_time_factor", value=rtf),
        *[Parameter(k, value=v) for k, v in fault.items()]], **kw))
    ana = graph.add(FaultAnalyzerNode(context=graph.context, parameter_overrides=[
        *ANA, Parameter("machine_id", value=machine)], **kw))
    return sim, ana


CASES = {
    "healthy": ({"eccentricity_m": 0.0}, "healthy"),
    "unbalance": ({"eccentricity_m": 5e-5}, "unbalance"),
    "inner_waviness": ({"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6,
                        "inner_waviness_order": 9}, "inner_race_waviness"),
    "inner_waviness_7": ({"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6,
                          "inner_waviness_order": 7}, "inner_race_waviness"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_live_diagnosis_reaches_injected_fault(ros_graph, case):
    """The latest fault reports name the injected fault; /diagnostics level matches."""
    fault, truth = CASES[case]
    _pair(ros_graph, fault)
    w = Watch(ros_graph.node("watch"))
    # from the 4th report on, the window no longer holds the start-up transient
    assert wait_for(lambda: w.count() >= 5, 120.0), "no fault reports"
    last = w.top(3)  # sliding windows: the majority of the latest three names the fault
    assert last.count(truth) >= 2, last
    st = w.last_status("bearing jis6306")
    assert st.name == "/fault_analyzer_node: bearing jis6306" and st.hardware_id == "m1"
    want = {"shaft speed (Hz)", "VC frequency (Hz)", "motion type", "top peaks"}

    def keys() -> set[str]:
        return {kv.key for kv in w.last_status("bearing jis6306").values}

    # a best-effort drop under load restarts the window, whose status then has no verdict
    # values until it is full again: wait for a window's status, not the instant one
    assert wait_for(lambda: want <= keys(), 30.0), keys()
    expected = Level.OK if truth == "healthy" else Level.ERROR
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is expected, 10.0), st.message


def test_runtime_fault_change_followed_by_diagnosis(ros_graph):
    """Inner-race waviness first, then at run time unbalance: the diagnosis follows."""
    sim, _ = _pair(ros_graph, CASES["inner_waviness"][0])
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.top(1) == ["inner_race_waviness"], 120.0), w.top(3)
    res = sim.set_parameters([Parameter("inner_waviness_pmax_m", value=0.0),
                              Parameter("eccentricity_m", value=5e-5)])
    assert all(r.successful for r in res)
    bad = sim.set_parameters([Parameter("inner_waviness_order", value=0)])[0]
    assert not bad.successful and "inner_waviness_order" in bad.reason
    assert wait_for(lambda: w.top(2) == ["unbalance", "unbalance"], 120.0), w.top(3)


def test_stale_when_simulator_stops_and_recovery(ros_graph):
    """Removing the simulator from the graph gives STALE within the timeout; re-adding recovers."""
    sim, _ = _pair(ros_graph, CASES["unbalance"][0])
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.count() >= 1, 120.0)
    ros_graph.executor.remove_node(sim)
    # STALE also means "no verdict yet" (collecting the first window): wait for the timeout
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is Level.STALE
                    and "no input for" in w.last_status("jis6306").message, 15.0)
    ros_graph.executor.add_node(sim)
    assert wait_for(lambda: level_of(w.last_status("jis6306")) is not Level.STALE, 30.0)


def test_two_namespaced_machines_diagnosed_independently(ros_graph):
    """/m1 healthy and /m2 unbalanced, each with its own analyzer and hardware id."""
    # two pairs on two cores: paced at 1.5x so neither falls behind (a dropped chunk
    # restarts a window)
    _pair(ros_graph, CASES["healthy"][0], ns="/m1", machine="m1", rtf=1.5)
    _pair(ros_graph, CASES["unbalance"][0], ns="/m2", machine="m2", rtf=1.5)
    node = ros_graph.node("watch")
    w1, w2 = Watch(node, "/m1/"), Watch(node, "/m2/")
    assert wait_for(lambda: w1.count() >= 4 and w2.count() >= 4, 120.0)
    assert w1.top(3).count("healthy") >= 2 and w2.top(3).count("unbalance") >= 2
    with w1.lock:
        hw = {s.hardware_id for s in w1.status}
    assert {"m1", "m2"} <= hw


def test_bad_input_is_skipped_and_node_keeps_running(ros_graph):
    """Garbage bytes, NaN chunks, zero-channel chunks and gaps are skipped with warnings;
    good data is analysed. (A dozen zero-channel chunks killed the analysis thread before
    issue 17: no report followed.) The status name is the fully qualified node name, the
    hardware id defaults to the namespace's (root: the default machine id)."""
    from rotorcm.messages import VIBRATION_TYPE, _cls, header
    from rotorcm.typestore import serialize

    ana = ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        *ANA, Parameter("shaft_speed_rpm", value=1200.0), Parameter("window_s", value=3.0),
        Parameter("spectrum_segment_s", value=3.0), Parameter("hop_s", value=0.5),
        Parameter("machine_id", value="machine")]))
    w = Watch(ros_graph.node("watch"))
    pub = ros_graph.node("feeder").create_publisher(VibrationChunk, "vibration/displacement",
                                                    SENSOR_QOS)
    assert wait_for(lambda: pub.get_subscription_count() >= 1, 10.0)
    fs, n = 2000.0, 200
    t = np.arange(60 * n) / fs
    x = 1e-6 * np.sin(2 * np.pi * 20.0 * t)
    for k in range(14):  # 3.5 s of zero-channel chunks: a full window
        empty = _cls(VIBRATION_TYPE)(header=header(k * 250_000_000, "s"), quantity=0,
                                     unit="m", sample_rate_hz=fs, first_sample_index=k * 500,
                                     samples_per_channel=500, channel_names=[],
                                     samples=np.zeros(0))
        pub.publish(serialize(empty, VIBRATION_TYPE))
        threading.Event().wait(0.01)

    def block(k, data):
        return encode_block(VibrationBlock(stamp_ns=int(k * n / fs * 1e9), frame_id="s",
                                           quantity=Quantity.DISPLACEMENT, unit="m",
                                           sample_rate_hz=fs, first_sample_index=k * n,
                                           channel_names=("x",), samples=data[None, :]))

    pub.publish(b"\x00\x01\x00\x00 definitely not a chunk")
    pub.publish(block(0, np.full(n, np.nan)))
    for k in range(60):
        if k != 5:  # a gap
            pub.publish(block(k, x[k * n:(k + 1) * n]))
        threading.Event().wait(0.01)
    assert wait_for(lambda: w.count() >= 1, 30.0), "good data after bad input was not analysed"
    assert ana.context.ok() and ana._worker.is_alive()
    with w.lock:
        assert w.reports[-1].shaft_hz == pytest.approx(20.0)
    st = w.last_status("jis6306")
    assert st.name == "/fault_analyzer_node: bearing jis6306" and st.hardware_id == "machine"
    # a parameter set to its current value keeps the window and the verdict; a change that
    # alters the analysis restarts the window but keeps the verdict, marked re-evaluating
    live = ana._live
    assert ana.set_parameters([Parameter("window_s", value=3.0)])[0].successful
    assert ana._live is live and "re-evaluating" not in ana._live.status(
        live.last_input_s).message
    assert ana.set_parameters([Parameter("window_s", value=2.9)])[0].successful
    assert ana._live is not live
    assert "re-evaluating: analysis parameters changed" in ana._live.status(
        live.last_input_s).message


def test_namespaced_default_machine_ids_give_distinct_statuses(ros_graph):
    """Two analyzers in /m1 and /m2 with the default machine_id: names and hardware ids
    differ (they were identical); with no input the status is STALE."""
    for ns in ("/m1", "/m2"):
        ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, namespace=ns,
                                        parameter_overrides=ANA))
    w = Watch(ros_graph.node("watch"))
    assert wait_for(lambda: w.last_status("/m1/") is not None
                    and w.last_status("/m2/") is not None, 15.0)
    s1, s2 = w.last_status("/m1/"), w.last_status("/m2/")
    assert s1.name == "/m1/fault_analyzer_node: bearing jis6306"
    assert s2.name == "/m2/fault_analyzer_node: bearing jis6306"
    assert (s1.hardware_id, s2.hardware_id) == ("m1", "m2")
    assert level_of(s1) is Level.STALE and "no input received yet" in s1.message


# --- parameters and who may change them (issue 17) ------------------------------------------

def _analyzer(graph, **overrides):
    """An analyzer node that is not spun: parameter sets run in place."""
    node = FaultAnalyzerNode(context=graph.context, parameter_overrides=[
        Parameter(k, value=v) for k, v in overrides.items()])
    graph.nodes.append(node)
    return node


def test_hop_longer_than_window_rejected_not_clamped(ros_graph):
    """hop_s > window_s is refused with the reason; a consistent pair is taken."""
    ana = _analyzer(ros_graph)
    res = ana.set_parameters([Parameter("hop_s", value=5.0)])[0]
    assert not res.successful and "hop_s=5.0" in res.reason and "window_s = 4" in res.reason
    assert ana.get_parameter("hop_s").value == 1.0
    ok = ana.set_parameters_atomically([Parameter("window_s", value=8.0),
                                        Parameter("hop_s", value=5.0)])
    assert ok.successful, ok.reason


@pytest.mark.parametrize(("name", "value"), [
    ("warn_confidence", 1.0), ("confirm_confidence", 1.0), ("stale_timeout_s", 3600.0),
    ("baseline_bag", "/etc/shadow")])
def test_alarm_thresholds_and_baseline_read_only_at_run_time(ros_graph, name, value):
    """Without allow_runtime_reconfigure:=true the set is refused and the reason says how."""
    ana = _analyzer(ros_graph)
    before = ana.get_parameter(name).value
    res = ana.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and "allow_runtime_reconfigure:=true" in res.reason, res.reason
    assert "MCAP" not in res.reason
    assert ana.get_parameter(name).value == before
    assert ana.set_parameters([Parameter("allow_runtime_reconfigure", value=True)])[0] \
        .successful is False


def test_thresholds_settable_when_allowed_and_change_logged(ros_graph, capfd):
    ana = _analyzer(ros_graph, allow_runtime_reconfigure=True)
    res = ana.set_parameters([Parameter("warn_confidence", value=0.5)])[0]
    assert res.successful, res.reason
    assert ana._live.policy.warn_confidence == 0.5
    assert "parameter warn_confidence: 0.3 -> 0.5" in capfd.readouterr().err


def test_baseline_outside_baseline_dir_is_no_oracle(ros_graph, tmp_path):
    """Existing and missing files outside baseline_dir get the same reply, naming no path."""
    base = tmp_path / "baselines"
    base.mkdir()
    (base / "escape").symlink_to("/etc")
    ana = _analyzer(ros_graph, allow_runtime_reconfigure=True, baseline_dir=str(base))
    reasons = set()
    for value in ("/etc/shadow", "/etc/passwd", "/etc/no_such_file_42", "../", "escape/passwd",
                  str(tmp_path)):
        res = ana.set_parameters([Parameter("baseline_bag", value=value)])[0]
        assert not res.successful
        reasons.add(res.reason.replace(repr(value), "<value>"))
    assert len(reasons) == 1, reasons
    (reason,) = reasons
    assert "/etc" not in reason and str(tmp_path) not in reason and "MCAP file" not in reason
    assert ana.get_parameter("baseline_bag").value == ""


def test_runtime_baselines_disabled_without_baseline_dir(ros_graph):
    ana = _analyzer(ros_graph, allow_runtime_reconfigure=True)
    res = ana.set_parameters([Parameter("baseline_bag", value="healthy")])[0]
    assert not res.successful and "baseline_dir is empty" in res.reason


def test_baseline_loads_off_the_parameter_callback(ros_graph, monkeypatch):
    """The set returns while the bag is still loading; the baseline is swapped in after."""
    import fault_analyzer_node.runtime as node_mod

    gate = threading.Event()
    real = node_mod.baseline_from_bag

    def slow(*args, **kwargs):
        gate.wait(10.0)
        return real(*args, **kwargs)

    monkeypatch.setattr(node_mod, "baseline_from_bag", slow)
    ana = _analyzer(ros_graph, allow_runtime_reconfigure=True,
                    baseline_dir=str(repo_root() / "bags"))
    t0 = time.monotonic()
    res = ana.set_parameters([Parameter("baseline_bag", value="healthy")])[0]
    took = time.monotonic() - t0
    assert res.successful, res.reason
    assert took < 5.0 and ana._live.baseline is None  # the callback did not wait for the bag
    gate.set()
    assert wait_for(lambda: ana._live.baseline is not None, 60.0)
    assert ana._live.baseline.shaft_hz == pytest.approx(25.0)


def test_baseline_load_failure_logged_node_keeps_running(ros_graph, tmp_path, capfd):
    """A bag that looks right but cannot be read: accepted, then the failure is logged and
    reported by the loader; the analysis goes on without a baseline."""
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("not: [a bag")
    ana = _analyzer(ros_graph, allow_runtime_reconfigure=True, baseline_dir=str(tmp_path))
    assert ana.set_parameters([Parameter("baseline_bag", value="broken")])[0].successful
    assert ana._loader.wait_idle(30.0)
    assert ana._loader.state.state == "failed" and "broken" in ana._loader.state.message
    assert "VC baseline not loaded" in capfd.readouterr().err
    assert ana._live.baseline is None and ana.context.ok()


@pytest.mark.parametrize(("name", "value"), [("bearing", "nope"), ("journal_channels", "a"),
                                             ("window_s", 0.05 * 0.5)])
def test_invalid_set_names_the_ros_parameter(ros_graph, name, value):
    ana = _analyzer(ros_graph)
    res = ana.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and name in res.reason, res.reason


def test_every_numeric_analyzer_parameter_has_a_range(ros_graph):
    from fault_analyzer_node.node_params import SPECS

    ana = _analyzer(ros_graph)
    for spec in SPECS:
        if isinstance(spec.default, bool | str):
            continue
        d = ana.describe_parameter(spec.name)
        (r,) = d.integer_range if isinstance(spec.default, int) else d.floating_point_range
        assert (r.from_value, r.to_value) == (spec.lo, spec.hi), spec.name


def test_startup_baseline_must_lie_under_baseline_dir(ros_graph, tmp_path):
    """With baseline_dir set, a start-up baseline_bag outside it ends the start-up
    (run_node prints the ERROR line) with the same path-free reason."""
    from rotorcm.errors import ParameterError

    with pytest.raises(ParameterError, match="under baseline_dir") as info:
        _analyzer(ros_graph, baseline_dir=str(tmp_path),
                  baseline_bag=str(repo_root() / "bags" / "healthy"))
    assert str(tmp_path) not in str(info.value)


def test_fusion_topics_bring_the_accelerometer_into_each_window(ros_graph):
    """Simulator with sensors displacement,acceleration and a 5 µm outer-race spall; the
    analyzer fuses vibration/acceleration with its displacement windows: the envelope's
    outer-race defect is reported live (displacement alone shows no impacts)."""
    ros_graph.add(RotorSimNode(context=ros_graph.context, parameter_overrides=[
        *SIM, Parameter("sensors", value="displacement,acceleration"),
        Parameter("shaft_speed_hz", value=25.0), Parameter("eccentricity_m", value=0.0),
        Parameter("outer_spall_depth_m", value=5e-6),
        # the example bag's 5 % accelerometer noise (rotorcm bags, ~20 m/s^2 RMS): a noise-free
        # simulated spall is a pure line spectrum that cepstral pre-whitening flattens
        # (docs/classification.md, h2), so without it only the windows whose impacts passed the
        # SK bound were called, and the test passed in 40 s or timed out at 180 s by chance
        Parameter("noise_acceleration_m_per_s2", value=1.0), Parameter("noise_seed", value=1)]))
    ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=[
        *ANA, Parameter("fusion_topics", value="vibration/acceleration")]))
    w = Watch(ros_graph.node("watch"))
    # best-effort transport may drop an acceleration chunk under load, which restarts that
    # stream's window (no fusion for one window length): wait for a fused window
    assert wait_for(lambda: "outer_race_defect" in w.top(6), 180.0), w.top(6)


def test_bearing_parameter_takes_a_catalogue_designation_or_a_toml_file(ros_graph, tmp_path):
    """Issue 19: ``bearing`` is a preset, a catalogue designation or a TOML file path; a
    malformed file is refused at run time naming the key."""
    from rotorcm.bearing_catalog import load_bearing

    f = tmp_path / "rig.toml"
    f.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 0.005969\n"
                 "pitch_diameter_m = 0.031623\n")
    ana = _analyzer(ros_graph, bearing=str(f))
    assert ana._live.bearing.name == "rig" and ana._live.bearing.n_balls == 8
    assert ana.set_parameters([Parameter("bearing", value="6310")])[0].successful
    assert ana._live.bearing == load_bearing("6310")
    f.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 0.005969\npitch_diamter_m = 0.03\n")
    res = ana.set_parameters([Parameter("bearing", value=str(f))])[0]
    assert not res.successful and "pitch_diamter_m" in res.reason, res.reason


def test_fit_service_without_a_forward_model_answers_with_the_reason(ros_graph):
    """A node built directly (no forward model, as in these tests) refuses ~/fit with the
    reason and keeps running (issue 16)."""
    from rotorcm_msgs.srv import FitFaults

    from fault_analyzer_node.fit_worker import NO_FORWARD_MODEL

    ana = ros_graph.add(FaultAnalyzerNode(context=ros_graph.context, parameter_overrides=ANA))
    client = ros_graph.node("client").create_client(FitFaults, "/fault_analyzer_node/fit")
    assert client.wait_for_service(timeout_sec=10.0)
    fut = client.call_async(FitFaults.Request())
    assert wait_for(fut.done, 30.0)
    assert not fut.result().success and fut.result().message == NO_FORWARD_MODEL
    assert ana._runtime.running


def test_a_raising_forward_model_is_a_note_and_the_node_goes_on(ros_graph):
    """A forward model whose fit raises (in a thread here): /diagnostics says why there is
    no size, the reports go on with the reason in size_note, the node stays alive."""
    from fault_analyzer_node.fit_worker import ForwardModel, WorkerMode

    def boom(job):
        raise ArithmeticError("the forward model diverged")

    model = ForwardModel(fit=boom, load_machine=lambda path: path, mode=WorkerMode.THREAD)
    ros_graph.add(RotorSimNode(context=ros_graph.context, parameter_overrides=[
        *SIM, Parameter("eccentricity_m", value=5e-5)]))
    ana = ros_graph.add(FaultAnalyzerNode(
        context=ros_graph.context, forward_model=model, parameter_overrides=[
            Parameter("window_s", value=3.2), Parameter("hop_s", value=1.0),
            Parameter("spectrum_segment_s", value=3.2), Parameter("diagnostics_period_s",
                                                                   value=0.25),
            Parameter("machine_file", value="machine.toml"),
            Parameter("fit_every_windows", value=1)]))
    w = Watch(ros_graph.node("watch"))
    note = "fit failed: ArithmeticError: the forward model diverged"

    def noted() -> bool:
        st = w.last_status("jis6306")
        return st is not None and any(kv.key == "fault size" and kv.value == note
                                      for kv in st.values)

    assert wait_for(noted, 60.0)
    n = w.count()
    assert wait_for(lambda: w.count() > n, 30.0)  # the reports go on
    with w.lock:
        last = w.reports[-1]
    assert last.hypotheses and last.hypotheses[0].size_note == note
    assert last.hypotheses[0].size_parameter == "" and math.isnan(last.hypotheses[0].size_value)
    assert ana._runtime.running
