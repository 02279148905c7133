"""rotorcm.apps.calibrate: the machine file and its use by analyze --machine --fit."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.calibrate import (
    calibrate_machine,
    machine_file_verdict,
    read_machine_file,
    write_machine_file,
)
from rotorcm.errors import ParameterError

FS = 5_000.0
CHANNELS = ("disc_x", "disc_y", "journal_l_x", "journal_l_y", "journal_r_x", "journal_r_y")


#: the preset's calibrated parameters, against which the machines below are drawn
KEYS = ("radial_gap_m", "eccentricity_m", "journal_damping_n_s_per_m", "shaft_stiffness_n_per_m")


@pytest.mark.parametrize("seed", [16, 2])
def test_calibration_from_the_preset_recovers_a_seeded_machine(tmp_path, seed):
    """From the jis6306 preset to a machine drawn with gap 0.6-2x, eccentricity 0.5-2x,
    damping 0.3-3x, stiffness 0.5-2x of the preset's at 2000-2700 rpm (where the journal
    damping shapes the VC and 1X levels; far below the resonance it does not, see
    docs/fault_size.md). Tolerances: gap 5 % (set by the journals' drop into the gap, to a
    fraction of a µm), stiffness 15 % (the disc's static sag sets it to 4 %, the local search
    trades it against damping: 10 % on seed 16), eccentricity and damping 20 % (the issue's
    size tolerance; damping 4.5 % on seed 16); misfit <= MISFIT_OK, the verdict the file
    records."""
    from rotorcm.apps.calibrate import MISFIT_OK

    rng = np.random.default_rng(seed)
    lims = {"radial_gap_m": (0.6, 2.0), "eccentricity_m": (0.5, 2.0),
            "journal_damping_n_s_per_m": (0.3, 3.0), "shaft_stiffness_n_per_m": (0.5, 2.0)}
    preset = SimParams.from_preset("jis6306")
    f = {k: float(np.exp(rng.uniform(*np.log(lims[k])))) for k in KEYS}
    hz = float(rng.uniform(2000.0, 2700.0)) / 60.0
    truth = preset.with_updates(shaft_speed_hz=hz, **{
        k: f[k] * float(preset.get_param(k)) for k in KEYS})
    disp = chunk_to_records(simulate(truth, 2.5, FS, 1.0))[0]
    cal = calibrate_machine(disp, hz, preset)
    assert cal.misfit <= MISFIT_OK and cal.converged
    got = {e.parameter: e.value for e in cal.estimates}
    for k, tol in zip(KEYS, (0.05, 0.2, 0.2, 0.15), strict=True):
        assert got[k] == pytest.approx(float(truth.get_param(k)), rel=tol), (k, f)
    path = tmp_path / "m.toml"
    write_machine_file(path, cal, source="test")
    back = read_machine_file(path)
    assert back.get_param("journal_damping_n_s_per_m") == pytest.approx(
        cal.params.get_param("journal_damping_n_s_per_m"))
    assert machine_file_verdict(path) == (True, cal.verdict())
    with pytest.raises(FileExistsError):  # a machine file is never replaced
        write_machine_file(path, cal, source="test")


def test_a_calibration_that_does_not_fit_says_so_in_the_file(tmp_path):
    from rotorcm.apps.calibrate import Calibration

    cal = Calibration(SimParams.from_preset("jis6306"), [], misfit=3.6)
    assert not cal.converged and cal.verdict().startswith("NOT CALIBRATED: misfit 3.60 > 1.5")
    path = tmp_path / "m.toml"
    write_machine_file(path, cal, source="test")
    assert machine_file_verdict(path) == (False, cal.verdict())
    assert "calibration_converged = false" in path.read_text()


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


def test_the_channel_map_checks_its_names():
    from rotor_sim_node.ball_rotor import CHANNEL_NAMES
    from rotorcm.apps.calibrate import apply_channel_map, parse_channel_map

    assert parse_channel_map("probe_x=disc_x, probe_y = disc_y,") == {
        "probe_x": "disc_x", "probe_y": "disc_y"}
    with pytest.raises(ParameterError, match="channels of the simulator: " +
                       ", ".join(CHANNEL_NAMES)):
        parse_channel_map("probe_x=disc_z")
    for bad in ("probe_x", "=disc_x", "probe_x=", "a=disc_x,a=disc_y"):
        with pytest.raises(ParameterError, match="--channel-map"):
            parse_channel_map(bad)
    p = SimParams.from_preset("jis6306", shaft_speed_hz=40.0)
    disp = chunk_to_records(simulate(p, 0.2, FS, 0.05))[0]
    with pytest.raises(ParameterError, match=r"channel map source.*channels of the record"):
        apply_channel_map(disp, {"probe_x": "disc_x"})
    assert apply_channel_map(disp, {"probe_x": "disc_x"}, strict=False) is not None
    with pytest.raises(ParameterError, match="one record channel per simulator channel"):
        apply_channel_map(disp, {"disc_y": "disc_x"})
    with pytest.raises(ParameterError, match="channels of the simulator"):
        apply_channel_map(disp, {"disc_x": "x"})
    swapped = apply_channel_map(disp, {"disc_x": "disc_y", "disc_y": "disc_x"})
    assert swapped.channel_names[:2] == ("disc_y", "disc_x")


def test_a_bad_channels_table_is_an_error_of_the_machine_file(tmp_path):
    from rotorcm.apps.calibrate import read_machine_channels

    bad = tmp_path / "bad.toml"
    bad.write_text('version = 1\n[machine]\n[channels]\nprobe_x = "probe"\n')
    with pytest.raises(ParameterError, match="channels of the simulator: disc_x, disc_y"):
        read_machine_file(bad)
    bad.write_text('version = 1\n[machine]\n[channels]\nprobe_x = 3\n')
    with pytest.raises(ParameterError, match=r"\[channels\]"):
        read_machine_channels(bad)


def test_a_renamed_bag_calibrates_and_fits_as_the_original(tmp_path, capsys):
    """A measured machine: the bags have no simulator parameters and their own channel
    names. ``calibrate --channel-map`` keeps the map in the machine file and
    ``analyze --fit --machine`` uses it: the renamed unbalanced bag is sized exactly as the
    same record under the simulator's names."""
    from rotorcm.apps.calibrate import read_machine_channels
    from rotorcm.apps.cli.main import main
    from rotorcm.apps.report.samples import write_records_bag

    own = ("p_dx", "p_dy", "p_lx", "p_ly", "p_rx", "p_ry")
    mapping = ",".join(f"{a}={b}" for a, b in zip(own, CHANNELS, strict=True))
    machine = SimParams.from_preset("jis6306", shaft_speed_hz=40.0)

    def bag(name, params, names):
        import dataclasses

        disp = chunk_to_records(simulate(params, 2.5, FS, 1.0))[0]
        disp = dataclasses.replace(disp, channel_names=names)
        return str(write_records_bag(tmp_path / name, {"vibration/displacement": disp}, None,
                                     custom_data={}))

    healthy = bag("healthy", machine, own)
    out = tmp_path / "m.toml"
    assert main(["calibrate", healthy, "-o", str(out), "--rpm", "2400",
                 "--preset", "jis6306"]) == 1  # the names are not the simulator's
    assert "channels of the simulator: disc_x" in capsys.readouterr().err
    assert not out.exists()
    assert main(["calibrate", healthy, "-o", str(out), "--rpm", "2400", "--preset", "jis6306",
                 "--channel-map", mapping]) == 0
    assert "calibrated: misfit" in capsys.readouterr().out
    assert read_machine_channels(out) == dict(zip(own, CHANNELS, strict=True))
    back = read_machine_file(out)
    for k in KEYS:
        assert float(back.get_param(k)) == pytest.approx(float(machine.get_param(k)), rel=0.2)
    unbalanced = machine.with_updates(eccentricity_m=1e-4)
    sizes = []
    for name, names in (("ub_own", own), ("ub_sim", CHANNELS)):
        b = bag(name, unbalanced, names)
        assert main(["analyze", b, "--fit", "--json", "--rpm", "2400", "--channel", names[0],
                     "--machine", str(out)]) == 0
        top = json.loads(capsys.readouterr().out)["faults"][0]
        assert top["type"] == "unbalance"
        sizes.append(top["size"]["value"])
    assert sizes[0] == pytest.approx(1e-4, rel=0.2)
    assert sizes[0] == pytest.approx(sizes[1], rel=1e-9)
