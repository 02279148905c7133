"""``rotorcm report``: one-line errors for bad input, a working run with --embed."""

from __future__ import annotations

import base64
import re

import numpy as np

from rotorcm.apps.cli.main import main
from rotorcm.apps.report.samples import write_records_bag
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock


def _two_tone_bag(path, *, with_speed: bool = True):
    """4 s of a 2-channel displacement record (x = cos, y = sin of 25 Hz) with keyphasor."""
    fs, f0 = 2000.0, 25.0
    t = np.arange(int(fs * 4)) / fs
    x = 1e-5 * np.cos(2 * np.pi * f0 * t)
    y = 1e-5 * np.sin(2 * np.pi * f0 * t)
    block = VibrationBlock(stamp_ns=10**9, frame_id="rotor", quantity=Quantity.DISPLACEMENT,
                           unit="m", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("disc_x", "disc_y"), samples=np.vstack([x, y]))
    kp = 10**9 + np.round(np.arange(100) / f0 * 1e9).astype(np.int64)
    shaft = ShaftReference(stamp_ns=10**9, frame_id="shaft",
                           keyphasor_ns=kp if with_speed else np.zeros(0, np.int64),
                           first_revolution_index=0, shaft_speed_hz=f0 if with_speed else 0.0,
                           shaft_angle_rad=0.0, interval_s=4.0)
    return write_records_bag(path, {"vibration/displacement": block}, shaft, custom_data={})


def test_missing_bag_is_one_line_error(tmp_path, capsys):
    """A bag that does not exist: exit 1, one ERROR line, no traceback."""
    assert main(["report", str(tmp_path / "nope"), "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ERROR: bag not found: {tmp_path / 'nope'}"]


def test_corrupt_bag_is_one_line_error(tmp_path, capsys):
    """A file that is not MCAP: exit 1, the reader's one-line reason."""
    bag = tmp_path / "bad"
    bag.mkdir()
    (bag / "bad_0.mcap").write_bytes(b"\x00garbage" * 100)
    assert main(["report", str(bag), "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: ") and "MCAP" in err[0]
    assert not (tmp_path / "out" / "report.html").exists()


def test_unknown_channel_and_bad_rpm(tmp_path, capsys):
    """--channel must exist (the error lists the channels); --rpm must be > 0."""
    bag = _two_tone_bag(tmp_path / "b")
    assert main(["report", str(bag), "-o", str(tmp_path / "o"), "--channel", "foo"]) == 1
    assert "channels are disc_x, disc_y" in capsys.readouterr().err
    assert main(["report", str(bag), "-o", str(tmp_path / "o"), "--rpm", "-5"]) == 1
    assert "--rpm must be > 0" in capsys.readouterr().err
    # --bearing takes a preset, a catalogue designation or a TOML file (issue 19): an
    # unknown one is a one-line ERROR before any output is made
    assert main(["report", str(bag), "-o", str(tmp_path / "o"), "--bearing", "nonsense"]) == 1
    assert "unknown bearing preset 'nonsense'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_no_speed_needs_rpm(tmp_path, capsys):
    """Without keyphasor or speed the report asks for --rpm; with --rpm it works."""
    bag = _two_tone_bag(tmp_path / "b", with_speed=False)
    assert main(["report", str(bag), "-o", str(tmp_path / "o")]) == 1
    assert "pass --rpm" in capsys.readouterr().err
    assert main(["report", str(bag), "-o", str(tmp_path / "o"), "--rpm", "1500",
                 "--embed"]) == 0
    html = (tmp_path / "o" / "report.html").read_text(encoding="utf-8")
    imgs = re.findall(r"src='data:image/png;base64,([^']+)'", html)
    assert imgs and all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in imgs)
    out = capsys.readouterr().out
    assert "wrote" in out and "not drawn: (d) Poincaré section" in out


def test_probe_pair_found_by_name(tmp_path):
    """Without disc_x/disc_y the first <name>_x/<name>_y pair is the probe (gas model:
    rotor): the x–y figures are drawn; without keyphasor the section is not."""
    from rotorcm.apps.report import ReportOptions, make_report

    fs, f0 = 2000.0, 25.0
    t = np.arange(int(fs * 4)) / fs
    xy = 1e-5 * np.vstack([np.cos(2 * np.pi * f0 * t), np.sin(2 * np.pi * f0 * t)])
    block = VibrationBlock(stamp_ns=10**9, frame_id="rotor", quantity=Quantity.DISPLACEMENT,
                           unit="m", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("rotor_x", "rotor_y"), samples=xy)
    bag = write_records_bag(tmp_path / "g", {"vibration/displacement": block}, None,
                            custom_data={})
    rep = make_report(bag, tmp_path / "o", ReportOptions(rpm=1500.0))
    assert rep.summary["probe"] == "rotor" and rep.summary["channel"] == "rotor_x"
    assert {f.key for f in rep.figures if f.file} >= {"orbit", "full_spectrum",
                                                      "phase_portraits"}
    poincare = next(f for f in rep.figures if f.key == "poincare")
    assert poincare.file is None and "keyphasor" in str(poincare.reason)


def test_nan_samples_do_not_crash(tmp_path):
    """NaN samples: the report is written, the loader notes them, the spectra say why they
    are missing, and the diagnosis is absent with the analyzer's reason."""
    from rotorcm.apps.report import ReportOptions, make_report

    fs = 2000.0
    t = np.arange(4000) / fs
    x = 1e-5 * np.vstack([np.cos(2 * np.pi * 25 * t), np.sin(2 * np.pi * 25 * t)])
    x[0, 100:110] = np.nan
    block = VibrationBlock(stamp_ns=10**9, frame_id="r", quantity=Quantity.DISPLACEMENT,
                           unit="m", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("disc_x", "disc_y"), samples=x)
    bag = write_records_bag(tmp_path / "n", {"vibration/displacement": block}, None,
                            custom_data={})
    rep = make_report(bag, tmp_path / "o", ReportOptions(rpm=1500.0))
    assert rep.diagnosis is None
    assert any("10 NaN/inf sample(s)" in n for n in rep.notes)
    spec = next(f for f in rep.figures if f.key == "spectrum")
    assert spec.file is None and "NaN" in str(spec.reason)
    assert (tmp_path / "o" / "report.html").is_file()


def test_fit_machine_file_options(tmp_path, capsys):
    """--machine is the machine file of --fit when there is no --trend-db (as in `rotorcm
    analyze --fit --machine`), --machine-file otherwise; an unreadable one, or one without
    --fit, is a one-line ERROR before any output is made."""
    bag = _two_tone_bag(tmp_path / "b")
    out = tmp_path / "o"
    assert main(["report", str(bag), "-o", str(out), "--fit", "--machine",
                 str(tmp_path / "none.toml")]) == 1
    assert "machine file='" in capsys.readouterr().err
    assert main(["report", str(bag), "-o", str(out), "--machine-file",
                 str(tmp_path / "none.toml")]) == 1
    assert "give --fit too" in capsys.readouterr().err
    assert main(["report", str(bag), "-o", str(out), "--fit", "--machine", "m.toml",
                 "--machine-file", "m.toml"]) == 1
    assert "once" in capsys.readouterr().err
    assert not out.exists()
