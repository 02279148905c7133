"""``rotorcm info`` / ``rotorcm repair`` through ``rotorcm.apps.cli.main.main``: output, exit
codes, and one-line errors (never a traceback) for bad input."""

from __future__ import annotations

import json
import os

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.bag import BagWriter
from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.paths import shared_dir
from rotorcm.typestore import serialize, typestore

ROSBAG2 = shared_dir() / "data" / "rosbag2"


def test_info_lists_topics_and_pretty_custom_data(tmp_path, capsys):
    """Topics, types, counts, rates, duration and the stored JSON, pretty-printed."""
    params = {"model": "jeffcott", "speed_hz": 25.0}
    write_synthetic_bag(tmp_path / "b", 40, custom_data={"rotorcm.sim_params":
                                                         json.dumps(params)})
    assert main(["info", str(tmp_path / "b")]) == 0
    out = capsys.readouterr().out
    assert "Status:            finished" in out
    assert "/rotor/vibration/displacement  rotorcm_msgs/msg/VibrationChunk  count 40" in out
    duration_s = 39 * 256 / 10_000.0 + 1e-6
    assert f"Duration:          {duration_s:.9f} s" in out
    assert f"rate {40 / duration_s:.2f} Hz" in out
    assert '    "speed_hz": 25.0' in out  # indented JSON


def test_info_on_rosbag2_split_bag(capsys):
    """The five-file rosbag2 bag is summarized with all files."""
    assert main(["info", str(ROSBAG2 / "wbag")]) == 0
    out = capsys.readouterr().out
    assert "wbag_4.mcap" in out and "Messages:          6074" in out


def _kill_writer(path, n=400):
    w = BagWriter(path, chunk_size=8192)
    w.add_topic("/s", "std_msgs/msg/String")
    cls = typestore().types["std_msgs/msg/String"]
    for i in range(n):
        w.write("/s", 10 + i, serialize(cls(data="y" * 80 + str(i)), "std_msgs/msg/String"))
    return w  # never closed: as after SIGKILL


def test_info_flags_unfinished_and_repair_fixes_it(tmp_path, capsys):
    """info says UNFINISHED; repair rewrites every complete chunk; info then says finished."""
    bag = tmp_path / "k"
    _kill_writer(bag)
    with BagReader(bag) as r:
        recoverable = [m.raw for m in r.messages()]
    assert main(["info", str(bag)]) == 0
    assert "UNFINISHED" in capsys.readouterr().out
    assert main(["repair", str(bag)]) == 0
    out = capsys.readouterr().out
    assert f"{len(recoverable)} messages recovered" in out
    with BagReader(bag) as r:
        assert r.finished and [m.raw for m in r.messages()] == recoverable
    assert (bag / "k_0.mcap.unfinished").exists()  # the damaged original is kept
    assert main(["repair", str(bag)]) == 0
    assert "already finished" in capsys.readouterr().out


def test_repair_to_output_directory(tmp_path, capsys):
    """--output leaves the damaged bag untouched and writes a finished copy."""
    _kill_writer(tmp_path / "k")
    assert main(["repair", str(tmp_path / "k"), "-o", str(tmp_path / "fixed"),
                 "--compression", "zstd"]) == 0
    with BagReader(tmp_path / "fixed") as r:
        assert r.finished and r.topics["/s"].count > 0
    assert not (tmp_path / "k" / "metadata.yaml").exists()


def _make_bad(kind, tmp_path):
    bag = tmp_path / kind
    if kind == "missing":
        return bag
    if kind == "no_metadata_no_mcap":
        bag.mkdir()
        return bag
    if kind == "garbage":
        bag.mkdir()
        (bag / "bag_0.mcap").write_bytes(os.urandom(4096))
        return bag
    if kind == "empty":
        bag.mkdir()
        (bag / "bag_0.mcap").write_bytes(b"")
        return bag
    write_synthetic_bag(bag, 5)
    f = bag / f"{kind}_0.mcap"
    if kind == "truncated":
        os.remove(bag / "metadata.yaml")
        f.write_bytes(f.read_bytes()[:150])
    return bag


@pytest.mark.parametrize("command", ["info", "repair", "play"])
@pytest.mark.parametrize("kind", ["missing", "no_metadata_no_mcap", "garbage", "empty",
                                  "truncated"])
def test_bad_input_is_one_line_error(command, kind, tmp_path, capsys):
    """Nothing readable → exit 1, exactly one 'ERROR:' line on stderr, no traceback."""
    bag = _make_bad(kind, tmp_path)
    assert main([command, str(bag)]) == 1
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("ERROR:")]
    assert len(lines) == 1, err
    assert "Traceback" not in err


def test_unknown_type_bag_plays_with_warning_only(tmp_path, capfd):
    """info succeeds on a bag with an uninstalled type; play skips that topic."""
    with BagWriter(tmp_path / "u") as w:
        w.add_topic("/u", "nope_msgs/msg/Missing")
        w.write("/u", 5, b"\x00\x01\x00\x00")
    assert main(["info", str(tmp_path / "u")]) == 0
    assert "nope_msgs/msg/Missing" in capfd.readouterr().out
    assert main(["play", str(tmp_path / "u"), "--domain-id", "97"]) == 1
    err = capfd.readouterr().err  # rclpy's logger writes to fd 2
    assert "skipping /u: message type 'nope_msgs/msg/Missing' is not installed" in err
    assert "ERROR: nothing to play" in err and "Traceback" not in err


def _crafted(tmp_path, how):
    """A victim bag beside a crafted bag that names the victim's file (issue 17)."""
    import yaml

    victim, bag = tmp_path / "victim", tmp_path / "crafted"
    write_synthetic_bag(victim, 5)
    write_synthetic_bag(bag, 3)
    target = victim / "victim_0.mcap"
    meta = bag / "metadata.yaml"
    if how == "symlink":
        os.remove(meta)
        os.remove(bag / "crafted_0.mcap")
        os.symlink("../victim/victim_0.mcap", bag / "crafted_0.mcap")
    else:
        node = yaml.safe_load(meta.read_text())
        rel = "../victim/victim_0.mcap" if how == "dotdot" else str(target)
        node["rosbag2_bagfile_information"]["relative_file_paths"] = ["crafted_0.mcap", rel]
        meta.write_text(yaml.safe_dump(node))
    return bag, target


@pytest.mark.parametrize(("how", "reason"), [("dotdot", "contains '..'"),
                                             ("absolute", "is absolute"),
                                             ("symlink", "leads outside the bag directory")])
@pytest.mark.parametrize("command", [["repair", "--force"], ["info"], ["repair"]])
def test_files_outside_the_bag_are_never_touched(how, reason, command, tmp_path, capsys):
    """repair / info of a bag naming a file outside its directory: one ERROR line with the
    reason, and the outside file is neither renamed nor changed."""
    bag, target = _crafted(tmp_path, how)
    before = target.read_bytes()
    assert main([command[0], str(bag), *command[1:]]) == 1
    err = capsys.readouterr().err
    assert [line for line in err.splitlines() if line.startswith("ERROR:")] == [
        line for line in err.splitlines() if reason in line], err
    assert target.read_bytes() == before
    assert sorted(p.name for p in target.parent.iterdir()) == ["metadata.yaml",
                                                                "victim_0.mcap"]


def test_repair_in_place_stages_inside_the_bag_only(tmp_path, capsys):
    """The in-place repair writes and removes its staging folder inside the bag directory:
    a folder beside the bag (even one named like the old staging folder) is not touched."""
    bag = tmp_path / "k"
    _kill_writer(bag)
    beside = tmp_path / ".k.repair-tmp"
    beside.mkdir()
    (beside / "thesis.tex").write_text("mine")
    assert main(["repair", str(bag)]) == 0
    assert (beside / "thesis.tex").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".k.repair-tmp", "k"]
    assert sorted(p.name for p in bag.iterdir()) == ["k_0.mcap", "k_0.mcap.unfinished",
                                                     "metadata.yaml"]
