"""``rotorcm import`` + ``rotorcm analyze`` on a measured CWRU record (and error paths)."""

from __future__ import annotations

import json

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.paths import shared_dir

CWRU = shared_dir() / "data" / "cwru"
OR007 = CWRU / "12k_Drive_End_OR007@6_0_130.mat"


@pytest.mark.skipif(not OR007.is_file(), reason="shared CWRU data not present")
def test_import_then_analyze_text_and_json(tmp_path, capsys):
    """Outer-race record 130 (Y1): readable diagnosis and the JSON contract."""
    bag = tmp_path / "or007"
    assert main(["import", str(OR007), "--out", str(bag)]) == 0
    assert "X130_DE_time" in capsys.readouterr().out
    assert main(["analyze", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "outer_race_defect" in text and "bearing skf6205 (custom_data rotorcm.import)" in text
    assert main(["analyze", str(bag), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"shaft_hz", "vc_hz", "motion", "faults", "peaks", "bearing", "sensor",
                        "notes", "overall", "iso20816", "confidence_basis"}
    # a measured accelerometer record is outside the calibration's simulated population:
    # its confidences are the rule scores, and the JSON says so (issue 15 item 5)
    assert out["confidence_basis"].startswith("score (no displacement record")
    assert "score" not in out["faults"][0]
    assert out["sensor"] == {"status": "ok", "problems": []}
    assert out["faults"][0]["type"] == "outer_race_defect"
    assert out["shaft_hz"] == pytest.approx(1796 / 60)
    assert main(["analyze", str(bag), "--json", "--rpm", "1750"]) == 0
    assert json.loads(capsys.readouterr().out)["shaft_hz"] == pytest.approx(1750 / 60)


def test_user_errors_are_one_line(tmp_path, capsys):
    assert main(["import", str(tmp_path / "x.mat"), "--out", str(tmp_path / "b")]) == 1
    assert "no such file" in capsys.readouterr().err
    assert main(["analyze", str(tmp_path / "nope")]) == 1
    assert "bag not found" in capsys.readouterr().err
    (tmp_path / "d").mkdir()
    assert main(["analyze", str(tmp_path / "d"), "--bearing", "xyz"]) == 1
    assert "unknown bearing preset" in capsys.readouterr().err


def test_simulated_bag_gets_calibrated_confidences_and_scores_opts_out(capsys):
    """issue 15 item 5 (h6): a simulated bag (displacement, rotor model in its custom_data) is
    inside the calibration's population: confidence = the map of the rule score, kept as
    ``score``; ``--scores`` reports the scores themselves. Same hypotheses either way."""
    from rotorcm.paths import repo_root

    bag = repo_root() / "bags" / "unbalance"
    if not bag.is_dir():
        pytest.skip("example bags not present")
    assert main(["analyze", str(bag), "--json"]) == 0
    cal = json.loads(capsys.readouterr().out)
    assert main(["analyze", str(bag), "--json", "--scores"]) == 0
    raw = json.loads(capsys.readouterr().out)
    assert cal["confidence_basis"].startswith("calibrated (")
    assert raw["confidence_basis"] == "score (calibration off)"
    assert [f["type"] for f in cal["faults"]] == [f["type"] for f in raw["faults"]]
    for c, r in zip(cal["faults"], raw["faults"], strict=True):
        assert c["score"] == r["confidence"] and "score" not in r
