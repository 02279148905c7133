"""fault_analyzer_node.offline + ``rotorcm analyze`` on a simulated bag (and gaps)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.offline import read_bag_record
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.cli.main import main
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
    from rotor_sim_node.params import SimParams

    params = SimParams.from_preset("jis6306", shaft_speed_hz=25.0)
    chunk = sim.simulate(params, 4.8, 5000.0, discard_s=1.0)
    disp, _vel, shaft = sim.chunk_to_records(chunk)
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
    top = json.loads(capsys.readouterr().out)["faults"][0]
    assert top["type"] == "excessive_clearance" and "journal excursion" in top["evidence"]
    assert main(["analyze", bag, "--journal-channels", "journal_l_x"]) == 1
    assert "journal_channels" in capsys.readouterr().err


def test_channel_list_parameter_values():
    from fault_analyzer_node._input import channel_list

    assert channel_list(" a, b ,,c ") == ("a", "b", "c")
    assert channel_list("") == ()


def test_baseline_option_of_analyze(capsys):
    """``--baseline``: the outer-race waviness bag is healthy alone and outer-race waviness
    against the healthy bag; a faulty baseline is used with a warning; a missing one is an
    error naming it."""
    from rotorcm.paths import repo_root

    bags = repo_root() / "bags"
    wavy = str(bags / "outer_waviness")
    assert main(["analyze", wavy, "--json", "--window-s", "3"]) == 0
    assert json.loads(capsys.readouterr().out)["faults"] == []
    assert main(["analyze", wavy, "--json", "--window-s", "3", "--baseline",
                 str(bags / "healthy")]) == 0
    top = json.loads(capsys.readouterr().out)["faults"][0]
    assert top["type"] == "outer_race_waviness" and "N = 7 or 9" in top["evidence"]
    assert main(["analyze", wavy, "--window-s", "3", "--baseline",
                 str(bags / "unbalance")]) == 0
    assert "is not healthy (unbalance" in capsys.readouterr().err
    assert main(["analyze", wavy, "--baseline", str(bags / "no_such_bag")]) == 1
    assert "baseline bag not found" in capsys.readouterr().err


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
