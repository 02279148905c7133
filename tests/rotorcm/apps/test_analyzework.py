"""``rotorcm analyze DIR``: a directory of bags on the study engine (issue 16 item 4).

The directory holds one simulated unbalance bag (e = 90 µm at 2400 rpm: e·Ω = 22.6 mm/s,
ISO 21940-11 G 40) and one corrupt bag (an ``.mcap`` file of garbage); on the synchronous
(serial) executor the corrupt one is reported with its error and the other is fitted.
"""

from __future__ import annotations

import argparse
import json
import pickle

import pytest

from rotorcm.apps.analyzework import (
    AnalyzeJob,
    BagResult,
    evaluate_job,
    is_bag,
    is_bag_directory,
    output_file,
)
from rotorcm.apps.cli.main import main


@pytest.fixture(scope="module")
def bag_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("bags")
    assert main(["simulate", "--preset", "jis6306", "--set", "eccentricity_m=9e-5",
                 "--speed-rpm", "2400", "--duration", "4", "--sample-rate", "2000",
                 "--out", str(root / "ub")]) == 0
    bad = root / "bad"
    bad.mkdir()
    (bad / "bad_0.mcap").write_bytes(b"\x00garbage" * 100)
    return root


def test_bags_and_directories_of_bags_are_told_apart(bag_dir, tmp_path):
    assert is_bag(bag_dir / "ub") and is_bag(bag_dir / "bad")
    assert is_bag_directory(bag_dir) and not is_bag_directory(bag_dir / "ub")
    assert not is_bag_directory(None) and not is_bag_directory(tmp_path / "missing")
    assert output_file("o", "x/run_3.mcap").name == "run_3.mcap.json"
    assert output_file("o", "x/run_3").name == "run_3.json"


def test_a_directory_is_fitted_and_a_corrupt_bag_reported(bag_dir, tmp_path, capsys):
    out = tmp_path / "fits"
    capsys.readouterr()
    assert main(["analyze", str(bag_dir), "--fit", "--json", "--serial", "--no-progress",
                 "--out", str(out)]) == 0
    cap = capsys.readouterr()
    lines = [json.loads(x) for x in cap.out.splitlines()]
    by_bag = {x["bag"]: x for x in lines}
    assert set(by_bag) == {str(bag_dir / "bad"), str(bag_dir / "ub")}
    bad = by_bag[str(bag_dir / "bad")]
    assert set(bad) == {"bag", "error"} and bad["error"].startswith("BagError: ")
    assert "MCAP" in bad["error"]
    top = by_bag[str(bag_dir / "ub")]["faults"][0]
    assert top["type"] == "unbalance" and top["size"]["parameter"] == "eccentricity_m"
    assert top["size"]["value"] == pytest.approx(9e-5, rel=0.15)
    assert top["balance_quality"]["grade"] == "G 40"
    assert "analysed 1 of 2 bag(s)" in cap.err and "1 failed; serial" in cap.err
    # one file per bag holding the bag's JSON line
    for bag, line in by_bag.items():
        assert json.loads(output_file(out, bag).read_text(encoding="utf-8")) == line
    # a second run would overwrite them: refused before any work, the files untouched
    before = output_file(out, bag_dir / "ub").read_text(encoding="utf-8")
    assert main(["analyze", str(bag_dir), "--json", "--serial", "--out", str(out)]) == 1
    assert "already exists" in capsys.readouterr().err
    assert output_file(out, bag_dir / "ub").read_text(encoding="utf-8") == before


def test_every_bag_failing_is_exit_1_and_text_mode_names_the_error(tmp_path, capsys):
    for name in ("x", "y"):
        (tmp_path / "d" / name).mkdir(parents=True)
        (tmp_path / "d" / name / f"{name}_0.mcap").write_bytes(b"nope" * 50)
    assert main(["analyze", str(tmp_path / "d"), "--serial", "--no-progress"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and all(": FAILED: BagError: " in x for x in out)


def test_directory_options_are_checked(bag_dir, tmp_path, capsys):
    ub = str(bag_dir / "ub")
    assert main(["analyze", ub, "--scheduler", "tcp://127.0.0.1:1"]) == 1
    assert "take(s) a directory of bags" in capsys.readouterr().err
    assert main(["analyze", str(bag_dir), "--serial", "--workers", "2"]) == 1
    assert "--serial runs in this process" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["analyze", str(tmp_path / "empty")]) == 1
    assert "no bags in" in capsys.readouterr().err


def test_a_job_never_raises_and_pickles_with_a_machine_model():
    """Any failure (here: options missing altogether) is the result's error; a job with a
    machine model (a SimParams) crosses to a Dask worker process."""
    from rotor_sim_node.params import SimParams

    res, carry = evaluate_job(AnalyzeJob(bag="nowhere", options={}), None)
    assert isinstance(res, BagResult) and carry is None
    assert res.result is None and res.error.startswith("AttributeError: ")
    assert res.as_json() == {"bag": "nowhere", "error": res.error}
    job = AnalyzeJob(bag="b", options={"machine_params": SimParams.from_preset("jis6306")})
    again = pickle.loads(pickle.dumps(job))
    assert again == job and isinstance(again.namespace(), argparse.Namespace)
    assert again.namespace().bag == "b"
