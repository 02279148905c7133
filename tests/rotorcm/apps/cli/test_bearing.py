"""``rotorcm bearing show|list`` and ``--bearing FILE`` end to end (rotorcm.apps.cli.bearing)."""

from __future__ import annotations

import json

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.bearings import load_preset
from rotorcm.paths import repo_root

HEALTHY = repo_root() / "bags" / "healthy"


def test_show_catalogue_entry_json_and_text(capsys):
    assert main(["bearing", "show", "6205", "--json", "--rpm", "1797"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["kind"] == "catalogue" and out["name"] == "6205"
    assert out["boundary"] == pytest.approx({"bore_m": 0.025, "outside_diameter_m": 0.052,
                                             "width_m": 0.015})
    assert out["geometry"]["n_balls"] == 9
    f = load_preset("skf6205").frequencies(1.0)
    assert out["orders"]["BPFI"] == pytest.approx(f.bpfi_hz, rel=1e-6)
    assert out["frequencies_hz"]["BPFO"] == pytest.approx(f.bpfo_hz * 1797 / 60, rel=1e-6)
    assert "Harris" in out["formulas"] and "[CWRU]" in out["sources"]["balls"]
    assert main(["bearing", "show", "jis6306"]) == 0
    text = capsys.readouterr().out
    assert "8 balls" in text and "BPFO    3.0846" in text and "formulas:" in text


def test_list_holds_presets_and_both_series(capsys):
    assert main(["bearing", "list", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    names = {e["designation"] for e in out["catalogue"]}
    assert {f"62{k:02d}" for k in range(11)} | {f"63{k:02d}" for k in range(11)} <= names
    assert {p["name"] for p in out["presets"]} >= {"jis6306", "skf6205"}
    assert main(["bearing", "list"]) == 0
    assert "6310" in capsys.readouterr().out


def test_show_errors_are_one_line(tmp_path, capsys):
    assert main(["bearing", "show", "nsk9999"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: unknown bearing preset 'nsk9999'") and err.count("\n") == 1
    assert main(["bearing"]) == 1
    assert "sub-command" in capsys.readouterr().err


@pytest.mark.skipif(not (HEALTHY / "metadata.yaml").is_file(), reason="example bags absent")
def test_analyze_with_a_user_toml_file(tmp_path, capsys):
    """A TOML bearing of the issue's second data set (8 elements, d = 0.235 in, pitch
    1.245 in) drives the analysis: VC = BPFO order x shaft speed of that geometry."""
    f = tmp_path / "nice.toml"
    f.write_text("[bearing]\ndescription = 'issue 19 test rig'\nn_balls = 8\n"
                 "ball_diameter_m = 0.005969\npitch_diameter_m = 0.031623\n")
    assert main(["analyze", str(HEALTHY), "--json", "--bearing", str(f)]) == 0
    out = json.loads(capsys.readouterr().out)
    g = 0.005969 / 0.031623
    assert out["bearing"]["name"] == "nice" and out["bearing"]["n_balls"] == 8
    assert out["vc_hz"] == pytest.approx(out["shaft_hz"] * 4 * (1 - g), rel=1e-5)
    bad = tmp_path / "bad.toml"
    bad.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 'big'\npitch_diameter_m = 0.03\n")
    assert main(["analyze", str(HEALTHY), "--bearing", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: invalid parameter ball_diameter_m='big'")
    assert err.count("\n") == 1 and "bad.toml" in err
