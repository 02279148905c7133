"""``rotorcm calibrate``: argument checks (never replaces a file) and a bag without displacement."""

from __future__ import annotations

import argparse

import numpy as np

from rotorcm.apps.cli import calibrate
from rotorcm.apps.cli.main import main
from rotorcm.apps.report.samples import write_records_bag
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.signals import Quantity, VibrationBlock


def _args(**kw) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    calibrate.add_arguments(p)
    return p.parse_args([kw.pop("bag"), "-o", kw.pop("out"),
                         *[a for k, v in kw.items() for a in (f"--{k}", str(v))]])


def test_validate_names_the_problem(tmp_path):
    write_synthetic_bag(tmp_path / "b", 2)
    out = str(tmp_path / "m.toml")
    assert calibrate.validate(_args(bag=str(tmp_path / "b"), out=out)) is None
    missing = str(tmp_path / "nope")
    assert calibrate.validate(_args(bag=missing, out=out)) == f"bag not found: {missing}"
    (tmp_path / "m.toml").write_text("mine")
    assert "never replaces a file" in calibrate.validate(_args(bag=str(tmp_path / "b"), out=out))
    assert (tmp_path / "m.toml").read_text() == "mine"
    new = str(tmp_path / "n.toml")
    assert "unknown preset 'x'" in calibrate.validate(
        _args(bag=str(tmp_path / "b"), out=new, preset="x"))
    assert calibrate.validate(_args(bag=str(tmp_path / "b"), out=new, rpm=0)) == (
        "--rpm must be > 0, got 0.0")


def test_a_bag_without_displacement_is_one_error_line(tmp_path, capsys):
    acc = VibrationBlock(10**9, "acc", Quantity.ACCELERATION, "m/s^2", 1000.0, 0, ("a",),
                         np.random.default_rng(2).standard_normal((1, 2000)))
    bag = write_records_bag(tmp_path / "b", {"vibration/acceleration": acc}, None,
                            custom_data={})
    assert main(["calibrate", str(bag), "-o", str(tmp_path / "m.toml")]) == 1
    err = capsys.readouterr().err
    assert "calibrate needs a displacement record" in err
    assert not (tmp_path / "m.toml").exists()


def test_a_channel_map_to_no_simulator_channel_is_refused_before_calibrating(tmp_path):
    from rotor_sim_node.ball_rotor import CHANNEL_NAMES

    write_synthetic_bag(tmp_path / "b", 2)
    args = argparse.ArgumentParser()
    calibrate.add_arguments(args)
    ns = args.parse_args([str(tmp_path / "b"), "-o", str(tmp_path / "m.toml"),
                          "--channel-map", "probe_x=disc_x,probe_y=rotor_y"])
    msg = calibrate.validate(ns)
    assert msg is not None and "rotor_y" in msg and ", ".join(CHANNEL_NAMES) in msg
    ns = args.parse_args([str(tmp_path / "b"), "-o", str(tmp_path / "m.toml"),
                          "--channel-map", "probe_x=disc_x,probe_y=disc_y"])
    assert calibrate.validate(ns) is None
    assert ns.channels == {"probe_x": "disc_x", "probe_y": "disc_y"}
