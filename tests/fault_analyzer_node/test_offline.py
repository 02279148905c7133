"""fault_analyzer_node.offline + ``rotorcm analyze`` on a simulated bag (and gaps)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.offline import read_bag_record
from rotorcm.apps.cli.main import main
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.importers.bag import write_record_bag


def test_synthetic_bag_record_and_keyphasor(tmp_path):
    """The lead's synthetic bag: blocks concatenated, keyphasor merged, speed from it."""
    written = write_synthetic_bag(tmp_path / "b", 20)
    rec = read_bag_record(tmp_path / "b")
    n_vib = sum(1 for t, _, _ in written if t.endswith("displacement"))
    assert n_vib == 20 and rec.block.n_samples > 0 and rec.notes == []
    assert rec.shaft is not None and rec.shaft.keyphasor_ns.size >= 2
    assert np.all(np.diff(rec.shaft.keyphasor_ns) > 0)


def test_simulated_unbalance_bag_analyzed_by_cli(tmp_path, capsys):
    """Simulated run (JIS 6306, 1500 rpm, e = 50 µm) → bag → ``rotorcm analyze``."""
    sim = pytest.importorskip("rotor_sim_node.ball_rotor")
    from rotor_sim_node.chunk import chunk_to_records
    from rotor_sim_node.params import SimParams

    params = SimParams.from_preset("jis6306", shaft_speed_hz=25.0)
    chunk = sim.simulate(params, 4.8, 5000.0, discard_s=1.0)
    disp, _vel, shaft = chunk_to_records(chunk)
    write_record_bag(tmp_path / "sim", disp, shaft, {"source": "rotor_sim_node",
                                                     "bearing": "jis6306"})
    assert main(["analyze", str(tmp_path / "sim"), "--window-s", "2.4"]) == 0
    text = capsys.readouterr().out
    assert "unbalance" in text and "shaft 25.000 Hz" in text and "motion:" in text
    assert main(["analyze", str(tmp_path / "sim"), "--json", "--window-s", "2.4"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["faults"][0]["type"] == "unbalance"
    assert out["vc_hz"] == pytest.approx(25.0 * 3.0846154, rel=1e-6)
    assert out["bearing"]["name"] == "jis6306"


def test_journal_channels_option_of_analyze(capsys):
    """``--journal-channels``: the clearance judged from the journal excursion (example bag
    bags/clearance, γ0 = 40 µm against the preset's 20 µm); an odd list is a clear error."""
    from rotorcm.paths import repo_root

    bag = str(repo_root() / "bags" / "clearance")
    names = "journal_l_x,journal_l_y,journal_r_x,journal_r_y"
    assert main(["analyze", bag, "--json", "--journal-channels", names]) == 0
    faults = {f["type"]: f for f in json.loads(capsys.readouterr().out)["faults"]}
    clear = faults["excessive_clearance"]  # the bag holds a 50 µm unbalance as well
    assert clear.get("score", clear["confidence"]) > 0.6  # the rule score (uncalibrated)
    assert "journal excursion" in clear["evidence"]
    assert "disc eccentricity 50.0 µm" in faults["unbalance"]["evidence"]
    assert main(["analyze", bag, "--journal-channels", "journal_l_x"]) == 1
    assert "journal_channels" in capsys.readouterr().err


def test_channel_list_parameter_values():
    from fault_analyzer_node._input import channel_list

    assert channel_list(" a, b ,,c ") == ("a", "b", "c")
    assert channel_list("") == ()


def test_baseline_option_of_analyze(capsys):
    """``--baseline``: the outer-race waviness bag shows no outer-race fault alone (at most the
    capped clearance call of its deeper VC line) and outer-race waviness against the healthy
    bag; a faulty baseline is used with a warning; a missing one is an error naming it."""
    from rotorcm.paths import repo_root

    bags = repo_root() / "bags"
    wavy = str(bags / "outer_waviness")
    assert main(["analyze", wavy, "--json", "--window-s", "3"]) == 0
    # alone, the waviness adds no line of its own: it deepens the VC line, which the clearance
    # rule without a reference reads against the contact law (a loose gap deepens it too), so
    # at most that ambiguous call, never confident, and saying an outer-race fault fits as well
    alone = json.loads(capsys.readouterr().out)["faults"]
    assert all(f["type"] == "excessive_clearance" and f["confidence"] < 0.7
               and "an outer-race fault modulates VC too" in f["evidence"] for f in alone)
    assert main(["analyze", wavy, "--json", "--window-s", "3", "--baseline",
                 str(bags / "healthy")]) == 0
    top = json.loads(capsys.readouterr().out)["faults"][0]
    assert top["type"] == "outer_race_waviness" and "N = 7 or 9" in top["evidence"]
    assert main(["analyze", wavy, "--window-s", "3", "--baseline",
                 str(bags / "unbalance")]) == 0
    assert "is not healthy (unbalance" in capsys.readouterr().err
    assert main(["analyze", wavy, "--baseline", str(bags / "no_such_bag")]) == 1
    assert "baseline bag not found" in capsys.readouterr().err


# ----------------------------------------------------------- issue 17: truthful offline
FS_T, F_T = 5000.0, 25.0


def _record_bag(path, kind: str, duration_s: float = 4.0) -> str:
    """JIS 6306 displacement record at 25 Hz (1X 1 µm over VC 0.2 µm) with a keyphasor:
    ``good``, ``flat`` (dead sensor, all zero), ``nan`` (100 NaN samples), ``clip``."""
    from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

    t = np.arange(int(duration_s * FS_T)) / FS_T
    x = (1e-6 * np.cos(2 * np.pi * F_T * t) + 2e-7 * np.cos(2 * np.pi * 3.0846154 * F_T * t)
         + 1e-9 * np.random.default_rng(1).standard_normal(t.size))
    x = np.vstack([x, np.roll(x, 50)])
    if kind == "flat":
        x = np.zeros_like(x)
    elif kind == "nan":
        x[0, 1000:1100] = np.nan
    elif kind == "clip":
        x = np.clip(x, -0.8e-6, 0.8e-6)
    block = VibrationBlock(stamp_ns=0, frame_id="disc", quantity=Quantity.DISPLACEMENT,
                           unit="m", sample_rate_hz=FS_T, first_sample_index=0,
                           channel_names=("disc_x", "disc_y"), samples=x)
    kp = (np.arange(int(duration_s * F_T) + 1) / F_T * 1e9).astype(np.int64)
    shaft = ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=kp,
                           first_revolution_index=0, shaft_speed_hz=F_T, shaft_angle_rad=0.0,
                           interval_s=duration_s)
    write_record_bag(path, block, shaft, {"bearing": "jis6306"})
    return str(path)


def _empty_channel_bag(path) -> str:
    """Chunks with channel_names [] and samples_per_channel 500 (issue 17)."""
    from rotorcm.bag.synthetic import SENSOR_OFFER
    from rotorcm.bag.writer import BagWriter
    from rotorcm.messages import VIBRATION_TYPE, _cls, header
    from rotorcm.typestore import serialize

    with BagWriter(path) as w:
        w.add_topic("/vibration/displacement", VIBRATION_TYPE, (SENSOR_OFFER,))
        for k in range(5):
            msg = _cls(VIBRATION_TYPE)(header=header(k * 100_000_000, "x"), quantity=0,
                                       unit="m", sample_rate_hz=5000.0,
                                       first_sample_index=k * 500, samples_per_channel=500,
                                       channel_names=[], samples=np.zeros(0))
            w.write("/vibration/displacement", k * 100_000_000,
                    serialize(msg, VIBRATION_TYPE))
    return str(path)


def _analyze_json(bag, capsys, *extra):
    assert main(["analyze", bag, "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_sound_record_keeps_the_contract_and_adds_sensor_and_notes(tmp_path, capsys):
    out = _analyze_json(_record_bag(tmp_path / "good", "good"), capsys)
    assert {"shaft_hz", "vc_hz", "motion", "faults", "peaks", "bearing"} <= set(out)
    assert out["sensor"] == {"status": "ok", "problems": []} and out["notes"] == []
    top = out["faults"][0] if out["faults"] else {}
    assert top.get("score", top.get("confidence", 0.0)) > 0.5  # a verdict is given


@pytest.mark.parametrize(("kind", "problem"), [("flat", "disc_x: flat line"),
                                               ("nan", "disc_x: non-finite samples"),
                                               ("clip", "disc_x: clipping")])
def test_sensor_fault_declines_the_diagnosis(tmp_path, capsys, kind, problem):
    """A dead sensor was "healthy, period-1"; NaN samples an error; a clipped 1X a fault
    verdict. Now: sensor fault, no verdict, the reason in notes[], text output says so."""
    bag = _record_bag(tmp_path / kind, kind)
    out = _analyze_json(bag, capsys)
    assert out["sensor"]["status"] == "fault"
    assert any(p.startswith(problem) for p in out["sensor"]["problems"])
    assert out["faults"] == [] and out["motion"] == "unknown"
    assert any("no fault diagnosis on this data" in n for n in out["notes"])
    assert main(["analyze", bag]) == 0
    text = capsys.readouterr().out
    assert "sensor: fault" in text and "diagnosis: none (sensor fault:" in text
    assert "healthy" not in text


def test_short_record_gets_a_note_and_no_verdict(tmp_path, capsys):
    """0.2 s (5 shaft turns at 25 Hz) said "healthy" without a warning."""
    bag = _record_bag(tmp_path / "short", "good", duration_s=0.2)
    out = _analyze_json(bag, capsys)
    assert out["faults"] == [] and out["sensor"]["status"] == "ok"
    assert any("5.0 shaft turns" in n and "at least 50" in n for n in out["notes"])
    assert main(["analyze", bag]) == 0
    text = capsys.readouterr().out
    assert "diagnosis: none (record of 0.2 s" in text and "healthy" not in text


@pytest.mark.parametrize("command", ["analyze", "report"])
def test_bag_of_empty_channel_chunks_is_one_error_line(tmp_path, capsys, command):
    """Was a traceback (argmax of an empty sequence; IndexError in report/build.py)."""
    bag = _empty_channel_bag(tmp_path / "empty")
    extra = ["-o", str(tmp_path / "rep")] if command == "report" else []
    assert main([command, bag, "--rpm", "1500", *extra]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR:") and "Traceback" not in err and len(err.splitlines()) == 1


def test_negative_peaks_rejected(tmp_path, capsys):
    bag = _record_bag(tmp_path / "good", "good")
    assert main(["analyze", bag, "--peaks", "-3"]) == 1
    assert "--peaks must be >= 0, got -3" in capsys.readouterr().err


def test_faulty_sensor_bag_cannot_be_a_baseline(tmp_path, capsys):
    good = _record_bag(tmp_path / "good", "good")
    flat = _record_bag(tmp_path / "flat", "flat")
    assert main(["analyze", good, "--baseline", flat]) == 1
    assert "cannot serve as a baseline: sensor fault" in capsys.readouterr().err


def test_stream_checks_of_a_bag_record(tmp_path):
    """read_bag_record checks the stream: blocks whose stamps run 10 % fast of the
    declared rate are a sample-rate problem that analyze() counts."""
    from fault_analyzer_node.analysis import analyze
    from rotorcm.bag.synthetic import SENSOR_OFFER
    from rotorcm.bag.writer import BagWriter
    from rotorcm.bearings import load_preset
    from rotorcm.messages import VIBRATION_TYPE, encode_block
    from rotorcm.signals import Quantity, VibrationBlock

    t = np.arange(int(4 * FS_T)) / FS_T
    x = 1e-6 * np.cos(2 * np.pi * F_T * t) + 1e-9 * np.random.default_rng(2).standard_normal(
        t.size)
    with BagWriter(tmp_path / "fast") as w:
        w.add_topic("/vibration/displacement", VIBRATION_TYPE, (SENSOR_OFFER,))
        for k in range(40):
            stamp = int(k * 0.1 * 0.9 * 1e9)
            w.write("/vibration/displacement", stamp, encode_block(VibrationBlock(
                stamp_ns=stamp, frame_id="d", quantity=Quantity.DISPLACEMENT, unit="m",
                sample_rate_hz=FS_T, first_sample_index=k * 500, channel_names=("x",),
                samples=x[None, k * 500:(k + 1) * 500])))
    rec = read_bag_record(tmp_path / "fast")
    assert not rec.sensor.ok and "stamps imply 5555.56 Hz" in rec.sensor.message
    d = analyze(rec.block, bearing=load_preset("jis6306"), shaft_hz=F_T,
                stream_health=rec.sensor)
    assert not d.has_verdict and d.faults == [] and not d.sensor.ok


def test_analyze_fuses_every_quantity_of_the_bag(capsys):
    """bags/outer_spall holds displacement, velocity and acceleration: analysed together the
    envelope's impulsive outer-race defect comes first (the impact comb's waviness lines
    yield to it), and the evidence is the acceleration envelope."""
    from rotorcm.paths import repo_root

    bag = str(repo_root() / "bags" / "outer_spall")
    assert main(["analyze", bag, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["faults"][0]["type"] == "outer_race_defect"
    assert "squared envelope spectrum" in out["faults"][0]["evidence"]
    assert main(["analyze", bag, "--topic", "/vibration/displacement", "--json"]) == 0
    alone = json.loads(capsys.readouterr().out)
    assert all(f["type"] != "outer_race_defect" for f in alone["faults"])


def test_default_segment_is_75_turns_within_1_s_and_half_the_record():
    """The Welch segment rule shared by rotorcm analyze and rotorcm report."""
    from fault_analyzer_node.offline import default_segment_s
    from rotorcm.signals import ShaftReference

    def shaft(marks_s, speed_hz=0.0):
        kp = np.round(np.asarray(marks_s) * 1e9).astype(np.int64)
        return ShaftReference(0, "shaft", kp, 0, speed_hz, 0.0, 1.0)

    assert default_segment_s(10.0, None) == 1.0  # speed unknown
    assert default_segment_s(10.0, None, 25.0) == 3.0  # 75 turns at 25 Hz
    assert default_segment_s(10.0, None, 100.0) == 1.0  # at least 1 s
    assert default_segment_s(4.0, None, 10.0) == 2.0  # at most half the record
    assert default_segment_s(10.0, shaft(np.arange(20) / 15.0)) == pytest.approx(5.0)
    assert default_segment_s(10.0, shaft([0.5], speed_hz=30.0)) == pytest.approx(2.5)
    assert default_segment_s(10.0, shaft(np.arange(20) / 15.0), 25.0) == 3.0  # --rpm wins
