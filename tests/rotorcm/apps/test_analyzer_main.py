"""rotorcm.apps.analyzer_main: the analyzer executable with the simulator as the forward
model. A simulated faulty stream with a machine file gets its fault size in the FaultReport,
/diagnostics and ~/fit (in-process graph, short windows: the fit on 3.2 s of 5 kHz at the
simulator's default 1000 rpm, 53 turns)."""

from __future__ import annotations

import math
import threading
import tomllib
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport
from rotorcm_msgs.srv import FitFaults

from fault_analyzer_node.fit_worker import FitJob, WorkerMode
from fault_analyzer_node.node import FaultAnalyzerNode
from rotor_sim_node.node import RotorSimNode
from rotor_sim_node.params import SimParams
from rotorcm.apps.analyzer_main import SIMULATOR, MachineModel, fit_job, load_machine
from rotorcm.apps.calibrate import Calibration, healthy_start, write_machine_file
from rotorcm.errors import ParameterError
from rotorcm.paths import repo_root
from rotorcm.ros.testing import wait_for

PMAX_M = 1e-6  # inner-race waviness of the simulated machine, order 9
FAULT = {"eccentricity_m": 0.0, "inner_waviness_pmax_m": PMAX_M, "inner_waviness_order": 9}
SIM = [Parameter("sample_rate_hz", value=5000.0), Parameter("chunk_samples", value=500),
       Parameter("real_time_factor", value=4.0),
       *[Parameter(k, value=v) for k, v in FAULT.items()]]


def _machine_file(tmp_path: Path, name: str = "machine.toml",
                  channels: dict[str, str] | None = None) -> Path:
    """The simulated machine, healthy, as `rotorcm calibrate` writes it (with a channel map
    when given: `rotorcm calibrate --channel-map`)."""
    path = tmp_path / name
    write_machine_file(path, Calibration(params=healthy_start(SimParams.from_preset("jis6306")),
                                         estimates=[], misfit=0.0,
                                         channels=dict(channels or {})), source="test")
    return path


def _bad_channels_file(tmp_path: Path) -> Path:
    """A machine file whose [channels] map names a channel the simulator does not have."""
    path = _machine_file(tmp_path, "bad_channels.toml")
    path.write_text(path.read_text() + '\n[channels]\nprobe_x = "disc_z"\n')
    return path


def _analyzer(graph, **params):
    base = {"window_s": 3.2, "hop_s": 1.0, "spectrum_segment_s": 3.2,
            "stale_timeout_s": 5.0, "diagnostics_period_s": 0.25,
            "allow_runtime_reconfigure": True, **params}
    return graph.add(FaultAnalyzerNode(
        context=graph.context, forward_model=SIMULATOR,
        parameter_overrides=[Parameter(k, value=v) for k, v in base.items()]))


def _call(graph, request=None):
    client = graph.node("fit_client").create_client(FitFaults, "/fault_analyzer_node/fit")
    assert client.wait_for_service(timeout_sec=10.0)
    fut = client.call_async(request or FitFaults.Request())
    assert wait_for(fut.done, 150.0)
    return fut.result()


def test_console_script_is_the_app_main():
    """The executable users run can fit: pyproject's fault_analyzer_node script is this
    module's main, which builds the node with the simulator in a worker process."""
    doc = tomllib.loads((repo_root() / "pyproject.toml").read_text())
    assert doc["project"]["scripts"]["fault_analyzer_node"] == "rotorcm.apps.analyzer_main:main"
    assert SIMULATOR.mode is WorkerMode.PROCESS


def test_live_stream_gets_its_fault_size(ros_graph, tmp_path):
    """fit_every_windows 8 on a simulated inner-race waviness: a later FaultReport's top
    hypothesis carries inner_waviness_pmax_m in m with the window it came from, /diagnostics
    the estimate in µm, ~/fit answers with a fitted size; a bad machine file is refused at
    run time and the node keeps running with the old one."""
    ros_graph.add(RotorSimNode(context=ros_graph.context, parameter_overrides=SIM))
    ana = _analyzer(ros_graph, machine_file=str(_machine_file(tmp_path)), fit_every_windows=8)
    sized: list[FaultReport] = []
    keys: dict[str, str] = {}
    lock = threading.Lock()

    def on_report(msg):
        with lock:
            if msg.hypotheses and msg.hypotheses[0].size_parameter:
                sized.append(msg)

    def on_diag(msg):
        with lock:
            for st in msg.status:
                keys.update({kv.key: kv.value for kv in st.values})

    watch = ros_graph.node("watch")
    watch.create_subscription(FaultReport, "analysis/fault_report", on_report, 10)
    watch.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 50)
    # the first fit waits for 8 windows and a worker process: minutes on a loaded machine
    assert wait_for(lambda: bool(sized), 300.0), "no FaultReport with a fitted size"
    top = sized[0].hypotheses[0]
    assert top.fault_type == "inner_race_waviness"
    assert top.size_parameter == "inner_waviness_pmax_m" and top.size_unit == "m"
    # live 3.2 s windows at 5 kHz: the estimate within a factor 1.5 of the truth (the offline
    # fit of longer records recovers it within 20 %, tests/rotorcm/apps/test_fit.py)
    assert PMAX_M / 1.5 < top.size_value < PMAX_M * 1.5, top.size_value
    assert top.size_low <= top.size_value <= top.size_high and math.isfinite(top.misfit)
    assert top.size_note.startswith("fit of the window ending at "), top.size_note
    assert wait_for(lambda: "estimated inner_waviness_pmax (µm)" in keys, 30.0), keys
    assert "fit misfit" in keys and keys["fitted waviness order (lobes)"] == "9"
    # live fits off: the on-demand fit does not queue behind a periodic one
    assert ana.set_parameters([Parameter("fit_every_windows", value=0)])[0].successful

    answer = _call(ros_graph, FitFaults.Request(max_hypotheses=1))
    assert answer.success, answer.message
    assert answer.hypotheses[0].size_parameter == "inner_waviness_pmax_m"
    assert PMAX_M / 1.5 < answer.hypotheses[0].size_value < PMAX_M * 1.5
    assert answer.fit_s > 0 and answer.window_stamp.sec > 0

    bad = tmp_path / "bad.toml"
    bad.write_text("version = 1\n[machine]\nradial_gap_m = -1.0\n")
    res = ana.set_parameters([Parameter("machine_file", value=str(bad))])
    assert not res[0].successful and "machine_file" in res[0].reason, res[0].reason
    assert ana.get_parameter("machine_file").value.endswith("machine.toml")
    # a [channels] map onto no simulator channel: refused at set time with the reason
    res = ana.set_parameters([Parameter("machine_file", value=str(_bad_channels_file(tmp_path)))])
    assert not res[0].successful and "channels of the simulator: disc_x" in res[0].reason, \
        res[0].reason
    assert ana.get_parameter("machine_file").value.endswith("machine.toml")
    with lock:
        keys.clear()
    assert wait_for(lambda: "fault size" in keys or "fit misfit" in keys, 30.0)  # alive


def test_without_a_machine_file_fit_answers_with_the_reason(ros_graph):
    _analyzer(ros_graph)
    answer = _call(ros_graph)
    assert not answer.success
    assert answer.message.startswith("no machine model: machine_file is empty")


def test_fit_job_refuses_a_job_without_a_machine_model():
    job = FitJob(diagnosis=None, blocks=(), machine={"not": "a model"})  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="MachineModel"):
        fit_job(job)
    bare = FitJob(diagnosis=None, blocks=(), machine=SimParams.from_preset("jis6306"))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="MachineModel"):
        fit_job(bare)


def test_load_machine_reads_calibrate_files(tmp_path):
    machine = load_machine(str(_machine_file(tmp_path)))
    assert isinstance(machine, MachineModel) and machine.channels == {}
    assert machine.params.get_param("inner_waviness_pmax_m") == 0.0  # the healthy machine
    mapped = load_machine(str(_machine_file(tmp_path, "mapped.toml", {"probe_x": "disc_x"})))
    assert mapped.channels == {"probe_x": "disc_x"}
    with pytest.raises(ParameterError, match="machine file"):
        load_machine(str(tmp_path / "missing.toml"))
    with pytest.raises(ParameterError, match=r"\[channels\] target.*disc_z.*simulator: disc_x"):
        load_machine(str(_bad_channels_file(tmp_path)))


def test_a_bad_channel_map_rejects_the_machine_file_at_set_time(tmp_path):
    """Without ROS: the runtime with the simulator's loader refuses a machine file whose
    [channels] targets are not simulator channels (nothing changes, the analysis goes on)
    and takes a good mapped one."""
    import dataclasses
    import logging

    from fault_analyzer_node.node_params import SPECS
    from fault_analyzer_node.runtime import AnalyzerRuntime

    model = dataclasses.replace(SIMULATOR, mode=WorkerMode.THREAD, warm_up=None)
    rt = AnalyzerRuntime(params={s.name: s.default for s in SPECS},
                         log=logging.getLogger("test_analyzer_main"),
                         publish_results=lambda r: None, publish_status=lambda s: None,
                         forward_model=model)
    try:
        with pytest.raises(ParameterError, match=r"machine_file.*channels of the simulator"):
            rt.reconfigure({"machine_file": str(_bad_channels_file(tmp_path))})
        assert rt.params["machine_file"] == ""
        good = str(_machine_file(tmp_path, "mapped.toml", {"probe_x": "disc_x"}))
        rt.reconfigure({"machine_file": good})
        assert rt.params["machine_file"] == good and rt.fit_unavailable() == ""
        assert rt._machine.channels == {"probe_x": "disc_x"}
    finally:
        rt.close()


def _probe_window():
    """1.6 s of the simulated inner-race waviness at 25 Hz, its diagnosis with the waviness
    as the one hypothesis, and the record with the channels renamed probe_* (a measured
    machine's names)."""
    import dataclasses

    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.classify import FaultType, Hypothesis
    from rotor_sim_node.ball_rotor import simulate
    from rotor_sim_node.chunk import chunk_to_records
    from rotorcm.bearings import load_preset

    p = SimParams.from_preset("jis6306", shaft_speed_hz=25.0, **FAULT)
    disp, _, shaft = chunk_to_records(simulate(p, 1.6, 5000.0, 2.0))
    d = analyze(disp, bearing=load_preset("jis6306"), shaft=shaft,
                config=AnalyzerConfig(window_s=1.6))
    d = dataclasses.replace(d, faults=[Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.9, 0.5,
                                                  "test", 9)])
    probes = dataclasses.replace(disp, channel_names=tuple(
        c.replace("disc", "probe") for c in disp.channel_names))
    return d, probes


def test_fit_job_renames_the_window_by_the_channel_map():
    """A live window whose channels carry a measured machine's names is fitted only through
    the machine file's [channels] map (h2's apply_channel_map): without it the fit is
    skipped (the channels are not the model's), with it the waviness is sized; a map that
    would give the record one name twice is a note, not an exception."""
    d, probes = _probe_window()
    machine = MachineModel(healthy_start(SimParams.from_preset("jis6306")))
    bare = fit_job(FitJob(diagnosis=d, blocks=(probes,), machine=machine, max_fitted=1))
    assert not bare.faults and "channels are not the machine model's" in bare.notes[0]
    mapping = {c: c.replace("probe", "disc") for c in probes.channel_names}
    mapped = fit_job(FitJob(diagnosis=d, blocks=(probes,), max_fitted=1,
                            machine=MachineModel(machine.params, mapping)))
    assert mapped.notes == () and mapped.faults[0].size is not None
    assert mapped.faults[0].size["parameter"] == "inner_waviness_pmax_m"
    assert PMAX_M / 2 < mapped.faults[0].size["value"] < PMAX_M * 2
    clash = MachineModel(machine.params, {probes.channel_names[0]: probes.channel_names[1]
                                          .replace("probe", "disc"),
                                          probes.channel_names[1]: "disc_y"})
    answer = fit_job(FitJob(diagnosis=d, blocks=(probes,), machine=clash, max_fitted=1))
    assert not answer.faults and answer.notes[0].startswith("fit skipped: machine file "
                                                            "[channels]: "), answer.notes


def test_fitted_fault_carries_the_size_and_the_balance_grade():
    """An unbalance fit becomes plain data with its ISO 21940-11 grade at the measured
    speed: e = 30 µm at 25 Hz is e·Ω = 4.71 mm/s, G 6.3; an unfitted one keeps its reason."""
    from types import SimpleNamespace

    from fault_analyzer_node.classify import FaultType, Hypothesis
    from fault_analyzer_node.model_fit import SizeEstimate
    from rotorcm.apps.analyzer_main import fitted_fault
    from rotorcm.apps.fit import FitOutcome

    diag = SimpleNamespace(shaft_hz=25.0, unbalance=None)
    size = SizeEstimate(parameter="eccentricity_m", value=30e-6, low=25e-6, high=35e-6,
                        unit="m", misfit=0.5, residual_db=0.5, identifiable=True,
                        evaluations=12)
    f = fitted_fault(FitOutcome(Hypothesis(FaultType.UNBALANCE, 0.9, 0.5, "1X"), size), diag)
    assert (f.type, f.size["parameter"], f.size["value"], f.misfit) == \
        ("unbalance", "eccentricity_m", 30e-6, 0.5)
    assert f.balance["grade"] == "G 6.3" and f.balance["g_mm_s"] == pytest.approx(4.712, 1e-3)
    skipped = fitted_fault(FitOutcome(Hypothesis(FaultType.BALL_DEFECT, 0.7, 0.3, "BSF"), None,
                                      "no record of a quantity this fit uses"), diag)
    assert skipped.size is None and skipped.note == "no record of a quantity this fit uses"
    assert skipped.fault_fields() == {"size_note": "no record of a quantity this fit uses"}


def test_live_report_order_is_that_of_analyze_fit():
    """The FaultReport order while a fit is shown is ``rotorcm analyze --fit``'s
    (rotorcm.apps.fit.ranked): the more confident waviness fits badly (misfit 3, weight
    0.011) and falls behind the well-fitted spall; a hypothesis not fitted weighs 1."""
    from types import SimpleNamespace

    from fault_analyzer_node.classify import FaultType, Hypothesis
    from fault_analyzer_node.fit_worker import FitResult, FitState
    from fault_analyzer_node.model_fit import SizeEstimate
    from rotorcm.apps.analyzer_main import fitted_fault
    from rotorcm.apps.fit import FitOutcome, ranked

    def est(m):
        return SizeEstimate("x_m", 1e-6, 1e-6, 1e-6, "m", m, m, True, 10)

    wav = Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.8004, 0.5, "a", 9)
    spall = Hypothesis(FaultType.INNER_RACE_DEFECT, 0.7, 0.5, "b")
    unb = Hypothesis(FaultType.UNBALANCE, 0.0101, 0.1, "c")
    faults = [wav, spall, unb]
    outcomes = [FitOutcome(wav, est(3.0)), FitOutcome(spall, est(0.8))]
    offline = [h.type.value for h in ranked(faults, outcomes)]
    assert offline == ["inner_race_defect", "inner_race_waviness", "unbalance"]
    diag = SimpleNamespace(shaft_hz=25.0, unbalance=None)
    state = FitState()
    state.accept(FitResult(5, state.generation,
                           tuple(fitted_fault(o, diag) for o in outcomes)))
    dicts = [h.as_dict() for h in faults]
    live = state.annotate(dicts, 5, "no fit", [h.confidence for h in faults])
    assert [f["type"] for f in live] == offline
    assert live[0]["misfit"] == 0.8 and "size" not in live[2]
