"""rotorcm.apps.calibrate: the machine file and its use by analyze --machine --fit."""

from __future__ import annotations

import json

import pytest

from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.calibrate import calibrate_machine, read_machine_file, write_machine_file
from rotorcm.errors import ParameterError

FS = 10_000.0


def test_the_true_machine_is_a_fixed_point_of_the_calibration(tmp_path):
    truth = SimParams.from_preset("jis6306", shaft_speed_hz=40.0, journal_damping_n_s_per_m=2500,
                                  shaft_stiffness_n_per_m=3.5e7, radial_gap_m=1.4e-5,
                                  eccentricity_m=2.5e-5)
    disp = chunk_to_records(simulate(truth, 4.0, FS, 1.0))[0]
    cal = calibrate_machine(disp, 40.0, truth)
    assert cal.misfit < 1.0
    for e in cal.estimates:
        assert e.value == pytest.approx(float(truth.get_param(e.parameter)), rel=0.05)
    path = tmp_path / "m.toml"
    write_machine_file(path, cal, source="test")
    back = read_machine_file(path)
    assert back.get_param("journal_damping_n_s_per_m") == pytest.approx(
        cal.params.get_param("journal_damping_n_s_per_m"))
    with pytest.raises(FileExistsError):  # a machine file is never replaced
        write_machine_file(path, cal, source="test")


def test_a_bad_machine_file_names_what_is_wrong(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("version = 1\n[machine]\nradial_gap_m = -3.0\n")
    with pytest.raises(ParameterError, match="radial_gap_m"):
        read_machine_file(bad)
    bad.write_text("version = 7\n")
    with pytest.raises(ParameterError, match="version"):
        read_machine_file(bad)
    bad.write_text("not toml [")
    with pytest.raises(ParameterError, match="machine file"):
        read_machine_file(bad)


def test_calibrate_rejects_other_channels_and_quantities():
    from rotorcm.signals import Quantity

    p = SimParams.from_preset("jis6306", shaft_speed_hz=40.0)
    disp, vel, _ = chunk_to_records(simulate(p, 0.5, FS, 0.1))
    with pytest.raises(ParameterError, match="quantity"):
        calibrate_machine(vel, 40.0, p)
    import dataclasses

    renamed = dataclasses.replace(disp, channel_names=("a", "b", "c", "d", "e", "f"))
    with pytest.raises(ParameterError, match="channels"):
        calibrate_machine(renamed, 40.0, p)
    assert disp.quantity is Quantity.DISPLACEMENT


def test_analyze_fit_takes_the_machine_model_from_a_machine_file(
        tmp_path, capsys):
    from rotorcm.apps.calibrate import Calibration
    from rotorcm.apps.cli.main import main

    machine = SimParams.from_preset("jis6306")
    path = tmp_path / "machine.toml"
    write_machine_file(path, Calibration(machine, [], 0.0), source="preset")
    bag = tmp_path / "ub"
    assert main(["simulate", "--preset", "jis6306", "--set", "eccentricity_m=7e-5",
                 "--speed-rpm", "2400", "--duration", "4", "--sample-rate", "10000",
                 "--out", str(bag)]) == 0
    capsys.readouterr()
    assert main(["analyze", str(bag), "--machine", str(path)]) == 1  # needs --fit
    capsys.readouterr()
    assert main(["analyze", str(bag), "--fit", "--json", "--machine", str(path)]) == 0
    top = json.loads(capsys.readouterr().out)["faults"][0]
    assert top["type"] == "unbalance"
    assert top["size"]["value"] == pytest.approx(7e-5, rel=0.15)
