"""rotorcm/apps/cli/_output.py and its users: user data is never deleted (issue 17).

``demo --out DIR`` and ``bags --out DIR`` used to ``rmtree`` whatever was there (a folder
holding thesis.tex was deleted). Now they refuse unless the directory is a bag this
project wrote (or ``--force``), and never delete anything outside it.
"""

from __future__ import annotations

import json
import os

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.bag.synthetic import write_synthetic_bag


def _user_folder(path):
    path.mkdir(parents=True)
    (path / "thesis.tex").write_text("\\chapter{Rotors}")
    return path / "thesis.tex"


def _sim_bag(path, *extra):
    write_synthetic_bag(path, 3, custom_data={"rotorcm.sim_params": json.dumps({"a": 1})})
    for name in extra:
        (path / name).write_text("{}")
    return path


class _Stop(Exception):
    pass


def _no_ros(monkeypatch):
    """Stop the demo right where it would start its ROS graph (it never should here)."""
    import rotorcm.ros.testing as testing

    def stop(*a, **k):
        raise _Stop

    monkeypatch.setattr(testing, "RosGraph", stop)


def test_demo_refuses_a_user_folder(tmp_path, capsys, monkeypatch):
    _no_ros(monkeypatch)
    thesis = _user_folder(tmp_path / "work")
    assert main(["demo", "--out", str(tmp_path / "work")]) == 1
    err = capsys.readouterr().err
    assert "refusing to replace --out" in err and "--force" in err and "Traceback" not in err
    assert thesis.read_text() == "\\chapter{Rotors}"


def test_demo_refuses_a_demo_bag_holding_a_user_file(tmp_path, capsys, monkeypatch):
    _no_ros(monkeypatch)
    bag = tmp_path / "demo"
    write_synthetic_bag(bag, 3, custom_data={"rotorcm.demo": "live demo"})
    (bag / "notes.txt").write_text("mine")
    assert main(["demo", "--out", str(bag)]) == 1
    assert "holds files that are not part of the bag (notes.txt)" in capsys.readouterr().err
    assert (bag / "notes.txt").read_text() == "mine"


def test_demo_replaces_its_own_bag_or_anything_with_force(tmp_path, monkeypatch):
    """A demo bag (rotorcm.demo in custom_data, nothing else inside) is replaced; --force
    replaces a user folder; a link is unlinked, its target kept."""
    _no_ros(monkeypatch)
    bag = tmp_path / "demo"
    write_synthetic_bag(bag, 3, custom_data={"rotorcm.demo": "live demo"})
    with pytest.raises(_Stop):
        main(["demo", "--out", str(bag)])
    assert not bag.exists()
    _user_folder(tmp_path / "work")
    with pytest.raises(_Stop):
        main(["demo", "--out", str(tmp_path / "work"), "--force"])
    assert not (tmp_path / "work").exists()
    thesis = _user_folder(tmp_path / "elsewhere")
    os.symlink(tmp_path / "elsewhere", tmp_path / "link")
    with pytest.raises(_Stop):
        main(["demo", "--out", str(tmp_path / "link"), "--force"])
    assert not (tmp_path / "link").exists() and thesis.exists()


def _no_sim(monkeypatch):
    import rotor_sim_node.recording as recording

    def stop(*a, **k):
        raise _Stop

    monkeypatch.setattr(recording, "record_simulation", stop)


def test_bags_refuses_to_replace_user_data(tmp_path, capsys, monkeypatch):
    """OUT/healthy holding thesis.tex, or a README.md of the user's: refused, untouched."""
    _no_sim(monkeypatch)
    out = tmp_path / "out"
    thesis = _user_folder(out / "healthy")
    assert main(["bags", "--out", str(out), "--only", "healthy"]) == 1
    err = capsys.readouterr().err
    assert f"{out / 'healthy'} is not a bag written by rotorcm" in err and "--force" in err
    assert thesis.exists()
    (out / "healthy" / "thesis.tex").unlink()
    (out / "healthy").rmdir()
    (out / "README.md").write_text("# My project\n")
    assert main(["bags", "--out", str(out), "--only", "healthy"]) == 1
    assert "README.md is not the README this command writes" in capsys.readouterr().err
    assert (out / "README.md").read_text() == "# My project\n"


def test_bags_replaces_its_own_bags_and_other_files_stay(tmp_path, monkeypatch):
    """Example bags written by `rotorcm bags` (sim params, expected.json) are replaced;
    files of the folder that are not example bags are never touched, even with --force."""
    _no_sim(monkeypatch)
    out = tmp_path / "out"
    _sim_bag(out / "healthy", "expected.json")
    (out / "README.md").write_text("# Example bags\n\nold table\n")
    thesis = _user_folder(out / "mine")
    with pytest.raises(_Stop):
        main(["bags", "--out", str(out), "--only", "healthy"])
    assert not (out / "healthy").exists() and thesis.exists()
    _user_folder(out / "unbalance")
    with pytest.raises(_Stop):
        main(["bags", "--out", str(out), "--only", "unbalance", "--force"])
    assert not (out / "unbalance").exists() and thesis.exists()


def test_repository_example_bags_are_replaceable():
    """`make bags` regenerates bags/ in place: what it wrote passes the check."""
    from rotorcm.apps.cli.bags import CATALOG, replace_refusal
    from rotorcm.paths import repo_root

    bags = repo_root() / "bags"
    if not (bags / "healthy" / "metadata.yaml").is_file():
        pytest.skip("example bags not present")
    assert replace_refusal(bags, [e.name for e in CATALOG]) is None


@pytest.mark.parametrize(("setup", "why"), [
    ("missing", None),
    ("file", "is a file"),
    ("no_metadata", "no metadata.yaml"),
    ("other_bag", "no rotorcm.sim_params in custom_data"),
    ("extra_file", "holds files that are not part of the bag (thesis.tex)"),
    ("subdir", "holds files that are not part of the bag (sub)"),
    ("ours", None),
])
def test_replaceable_bag(setup, why, tmp_path):
    from rotorcm.apps.cli._output import replaceable_bag

    p = tmp_path / "b"
    if setup == "file":
        p.write_text("x")
    elif setup == "no_metadata":
        _user_folder(p)
    elif setup == "other_bag":
        write_synthetic_bag(p, 2)
    elif setup in ("extra_file", "subdir", "ours"):
        _sim_bag(p)
        if setup == "extra_file":
            (p / "thesis.tex").write_text("x")
        elif setup == "subdir":
            (p / "sub").mkdir()
    got = replaceable_bag(p, marker="rotorcm.sim_params")
    assert got is None if why is None else why in got


def test_remove_replaced_never_follows_a_link(tmp_path):
    from rotorcm.apps.cli._output import remove_replaced

    thesis = _user_folder(tmp_path / "target")
    os.symlink(tmp_path / "target", tmp_path / "link")
    remove_replaced(tmp_path / "link")
    assert not (tmp_path / "link").is_symlink() and thesis.exists()


def test_new_output_removes_only_what_it_created(tmp_path):
    from rotorcm.apps.cli._output import new_output

    new = tmp_path / "new"
    with pytest.raises(_Stop), new_output(new):
        new.mkdir()
        (new / "part.mcap").write_bytes(b"x")
        raise _Stop
    assert not new.exists()
    old = tmp_path / "old"
    thesis = _user_folder(old)
    with pytest.raises(_Stop), new_output(old):
        raise _Stop
    assert thesis.exists()


def test_output_dir_removes_created_parents_on_failure(tmp_path):
    from rotorcm.apps.cli._output import output_dir

    out = tmp_path / "a" / "b" / "c"
    with pytest.raises(_Stop), output_dir(out) as d:
        assert d.is_dir()
        raise _Stop
    assert not (tmp_path / "a").exists()
