"""``rotorcm study run`` / ``rotorcm study plot`` through the CLI entry point."""

from __future__ import annotations

import pytest
from test_study_cases import TINY

from rotorcm.apps.cli.main import main

ONE_D = TINY.replace("""  - parameter: radial_gap_m
    values: [0.0, 2.0e-6, 5.0e-6]
""", "").replace("points_per_task: 2", "points_per_task: 4")


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / "one_d.yaml"
    path.write_text(ONE_D)
    return path


def test_run_serial_resume_and_plot(study_file, tmp_path, capsys):
    """run writes results and a summary; a second run needs --resume; plot writes a PNG."""
    assert main(["study", "run", str(study_file), "--serial", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "4 points computed, 0 already present, 0 failed" in err
    assert main(["study", "run", str(study_file), "--serial", "--no-progress"]) == 1
    assert "ERROR: results already exist" in capsys.readouterr().err
    assert main(["study", "run", str(study_file), "--serial", "--resume", "--no-progress"]) == 0
    assert "0 points computed, 4 already present" in capsys.readouterr().err
    png = tmp_path / "bif.png"
    assert main(["study", "plot", str(tmp_path / "results"), "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["study", "plot", str(tmp_path / "results"), "-o", str(png),
                 "--coordinate", "disc_y_velocity"]) == 1
    assert "no Poincaré coordinate 'disc_y_velocity'" in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "message"), [
    (["study"], "give an action"),
    (["study", "run", "missing.yaml"], "study file missing.yaml not found"),
    (["study", "run", "{f}", "--serial", "--workers", "2"], "--serial runs in this process"),
    (["study", "run", "{f}", "--scheduler", "tcp://h:1", "--workers", "2"], "--workers sizes"),
    (["study", "plot", "nowhere", "-o", "x.png"], "results nowhere not found"),
])
def test_usage_errors_are_one_line(argv, message, study_file, capsys):
    """Bad combinations print one ERROR line and exit 1."""
    argv = [a.replace("{f}", str(study_file)) for a in argv]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert f"ERROR: {message}" in err and "Traceback" not in err


def test_malformed_file_names_the_field(tmp_path, capsys):
    """A bad field in the file is reported by name, without a traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(ONE_D.replace("steps: 4", "steps: -3"))
    assert main(["study", "run", str(bad), "--serial"]) == 1
    err = capsys.readouterr().err
    assert "sweep[0].grid.steps" in err and "Traceback" not in err
