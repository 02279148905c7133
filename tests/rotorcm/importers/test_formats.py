"""Every import format round trip: written with its own library, read back through
``rotorcm import`` into a bag, checked for samples, rate, quantity and unit; each malformed
file is a one-line ERROR with a non-zero exit (rotorcm.importers.formats + the CLI)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.offline import read_bag_records
from rotorcm.apps.cli.main import main
from rotorcm.importers.cwru import STANDARD_GRAVITY_M_S2 as G0
from rotorcm.importers.formats import Format, detect_format
from rotorcm.signals import Quantity

FS = 12_000.0
N = 30_000  # 2.5 s: 62 turns at 1500 rpm (more than the analyzer's 50)


def _signals() -> np.ndarray:
    """Two channels: a 100 Hz sine and seeded noise (stored units)."""
    t = np.arange(N) / FS
    rng = np.random.default_rng(1919)
    return np.vstack([0.5 * np.sin(2 * np.pi * 100.0 * t), 0.2 * rng.standard_normal(N)])


def _uff(path, x, *, unit="g", data_type=12):
    import pyuff

    t = np.arange(x.shape[1]) / FS
    sets = [pyuff.prepare_58(func_type=1, rsp_node=1, rsp_dir=k + 1, ref_node=0, ref_dir=0,
                             data=x[k], x=t, abscissa_spacing=1, id1=name,
                             ordinate_spec_data_type=data_type, ordinate_axis_units_lab=unit,
                             abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
                             orddenom_spec_data_type=0, z_axis_spec_data_type=0)
            for k, name in enumerate(("DE", "FE"))]
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")


def _tdms(path, x, *, unit="mm/s", fs2=FS, n2=None):
    from nptdms import ChannelObject, TdmsWriter

    with TdmsWriter(str(path)) as w:
        w.write_segment([
            ChannelObject("vibration", "DE", x[0], properties={"wf_increment": 1 / FS,
                                                               "unit_string": unit}),
            ChannelObject("vibration", "FE", x[1][:n2],
                          properties={"wf_increment": 1 / fs2, "unit_string": unit}),
        ])


def _wav(path, x):
    import soundfile as sf

    sf.write(str(path), x.T / 2.0, int(FS), subtype="PCM_24")  # +-1 full scale = 2 units


def _csv(path, x):
    np.savetxt(path, x.T, delimiter=",", header="left,right", comments="")


def _mat(path, x):
    from scipy.io import savemat

    savemat(path, {"bearing": {"gs": x[0][:, None], "sr": FS, "rate": 25.0},
                   "note": "struct as in the MFPT records"})


def _bag(path):
    (rec,) = read_bag_records(path)
    return rec


def _import(tmp_path, capsys, *args):
    out = tmp_path / "bag"
    rc = main(["import", *map(str, args), "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return out, cap.out


def test_uff_round_trip_then_analyze(tmp_path, capsys):
    """Type 58 via pyuff: two channels in g -> m/s^2; the import's bearing TOML and rpm
    drive rotorcm analyze on the bag."""
    x = _signals()
    _uff(tmp_path / "run.uff", x)
    toml = tmp_path / "rig.toml"
    toml.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 0.005969\n"
                    "pitch_diameter_m = 0.031623\n")
    bag, text = _import(tmp_path, capsys, tmp_path / "run.uff", "--rpm", 1500,
                        "--bearing", toml)
    assert "as uff (content)" in text
    rec = _bag(bag)
    b = rec.block
    assert b.channel_names == ("DE", "FE") and b.sample_rate_hz == FS
    assert b.quantity is Quantity.ACCELERATION and b.unit == "m/s^2"
    np.testing.assert_allclose(b.samples, x * G0, rtol=1e-10, atol=1e-12)
    assert rec.shaft.shaft_speed_hz == pytest.approx(25.0)
    meta = rec.custom_data["rotorcm.import"]
    assert meta["format"] == "uff" and meta["bearing_geometry"]["n_balls"] == 8
    toml.unlink()  # the bag keeps the geometry
    assert main(["analyze", str(bag), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shaft_hz"] == pytest.approx(25.0)
    assert out["vc_hz"] == pytest.approx(25.0 * 4 * (1 - 0.005969 / 0.031623), rel=1e-5)
    assert out["sensor"]["status"] == "ok"


def test_tdms_round_trip(tmp_path, capsys):
    x = _signals()
    _tdms(tmp_path / "run.tdms", x)
    bag, _ = _import(tmp_path, capsys, tmp_path / "run.tdms", "--channel", "FE")
    rec = _bag(bag)
    assert rec.block.channel_names == ("FE",) and rec.block.sample_rate_hz == pytest.approx(FS)
    assert rec.block.quantity is Quantity.VELOCITY and rec.block.unit == "m/s"
    np.testing.assert_allclose(rec.block.samples[0], x[1] * 1e-3, rtol=1e-12)
    assert rec.shaft is None  # no speed given: no shaft topic, analyze asks for --rpm
    assert main(["analyze", str(bag)]) == 1
    assert "pass --rpm" in capsys.readouterr().err


def test_wav_round_trip_full_scale(tmp_path, capsys):
    """PCM 24: fraction of full scale x --scale (full scale in --unit) -> SI."""
    x = _signals()
    _wav(tmp_path / "rec.wav", x)
    bag, _ = _import(tmp_path, capsys, tmp_path / "rec.wav", "--unit", "µm", "--scale", 2.0,
                     "--rpm", 1500)
    b = _bag(bag).block
    assert b.channel_names == ("ch0", "ch1") and b.sample_rate_hz == FS
    assert b.quantity is Quantity.DISPLACEMENT and b.unit == "m"
    np.testing.assert_allclose(b.samples, x * 1e-6, atol=2 * 2.0 * 2.0**-23 * 1e-6)


def test_csv_round_trip_header_names(tmp_path, capsys):
    x = _signals()
    _csv(tmp_path / "probes.csv", x)
    bag, _ = _import(tmp_path, capsys, tmp_path / "probes.csv", "--sample-rate", FS,
                     "--unit", "mil", "--quantity", "displacement")
    b = _bag(bag).block
    assert b.channel_names == ("left", "right") and b.sample_rate_hz == FS
    np.testing.assert_allclose(b.samples, x * 25.4e-6, rtol=1e-12)


def test_csv_time_column_gives_the_rate(tmp_path, capsys):
    t = np.arange(2000) / 5000.0
    np.savetxt(tmp_path / "t.csv", np.c_[t, np.sin(t)], delimiter=";", header="time;acc",
               comments="")
    bag, text = _import(tmp_path, capsys, tmp_path / "t.csv", "--unit", "m/s^2")
    b = _bag(bag).block
    assert b.channel_names == ("acc",) and b.sample_rate_hz == pytest.approx(5000.0)
    assert "time column" in text


def test_mat_struct_field_round_trip(tmp_path, capsys):
    """savemat of a struct: --variable bearing.gs, rate from the sibling field sr."""
    x = _signals()
    _mat(tmp_path / "baseline_1.mat", x)
    bag, text = _import(tmp_path, capsys, tmp_path / "baseline_1.mat", "--variable",
                        "bearing.gs", "--unit", "g", "--rpm", 1500, "--bearing", "6205")
    assert "variable bearing.sr" in text
    rec = _bag(bag)
    assert rec.block.sample_rate_hz == FS and rec.block.channel_names == ("gs",)
    np.testing.assert_allclose(rec.block.samples[0], x[0] * G0, rtol=1e-12)
    assert rec.custom_data["rotorcm.import"]["variable"] == "bearing.gs"


def test_mat_matrix_of_channels(tmp_path, capsys):
    from scipy.io import savemat

    x = _signals()
    savemat(tmp_path / "m.mat", {"acc": x.T, "fs": FS})
    bag, _ = _import(tmp_path, capsys, tmp_path / "m.mat", "--unit", "g")  # the only matrix
    b = _bag(bag).block
    assert b.channel_names == ("acc_0", "acc_1")
    np.testing.assert_allclose(b.samples, x * G0, rtol=1e-12)


def test_force_replaces_only_an_import_bag(tmp_path, capsys):
    x = _signals()
    _csv(tmp_path / "a.csv", x)
    args = ["import", str(tmp_path / "a.csv"), "--sample-rate", "1000", "--unit", "g",
            "--out", str(tmp_path / "bag")]
    assert main(args) == 0
    assert main(args) == 1
    assert "already exists" in capsys.readouterr().err
    assert main([*args, "--channel", "left", "--force"]) == 0
    assert _bag(tmp_path / "bag").block.channel_names == ("left",)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.txt").write_text("keep me")
    assert main([*args[:-1], str(mine), "--force"]) == 1
    assert "does not replace" in capsys.readouterr().err
    assert (mine / "thesis.txt").read_text() == "keep me"


def _malformed(tmp_path):
    """(name, file, extra args, expected text) of malformed inputs."""
    x = _signals()[:, :3000]
    _uff(tmp_path / "ok.uff", x)
    raw = (tmp_path / "ok.uff").read_bytes()
    (tmp_path / "cut.uff").write_bytes(raw[: int(len(raw) * 0.7)])
    _tdms(tmp_path / "ok.tdms", x)
    raw = (tmp_path / "ok.tdms").read_bytes()
    (tmp_path / "cut.tdms").write_bytes(raw[: len(raw) // 2])
    _tdms(tmp_path / "lengths.tdms", x, n2=2000)
    _tdms(tmp_path / "rates.tdms", x, fs2=FS / 2)
    _wav(tmp_path / "ok.wav", x)
    raw = (tmp_path / "ok.wav").read_bytes()
    (tmp_path / "cut.wav").write_bytes(raw[: len(raw) // 2])
    _mat(tmp_path / "ok.mat", x)
    raw = (tmp_path / "ok.mat").read_bytes()
    (tmp_path / "cut.mat").write_bytes(raw[: len(raw) // 2])
    (tmp_path / "v73.mat").write_bytes(b"MATLAB 7.3 MAT-file, Platform: GLNXA64".ljust(128)
                                       + b"\x89HDF\r\n\x1a\n")
    (tmp_path / "text.csv").write_text("a,b\n1,2\n3,x7\n")
    (tmp_path / "ragged.csv").write_text("a,b\n1,2\n3\n")
    (tmp_path / "fake.wav").write_text("not a sound\n")
    (tmp_path / "junk.bin").write_bytes(bytes(range(256)))
    unit = ["--unit", "g"]
    return [
        ("truncated uff", "cut.uff", [], "truncated"),
        ("truncated tdms", "cut.tdms", [], "truncated"),
        ("truncated wav", "cut.wav", unit, "truncated"),
        ("truncated mat", "cut.mat", ["--variable", "bearing.gs", *unit], "cannot read"),
        ("mat v7.3", "v73.mat", ["--variable", "x"], "v7.3"),
        ("missing variable", "ok.mat", ["--variable", "bearing.gz", *unit], "no field 'gz'"),
        ("struct, no field", "ok.mat", ["--variable", "bearing", *unit], "struct with fields"),
        ("string variable", "ok.mat", ["--variable", "note", *unit], "not a numeric array"),
        ("non-numeric csv", "text.csv", ["--sample-rate", "1000", *unit],
         "line 3, column 2: 'x7' is not a number"),
        ("ragged csv", "ragged.csv", ["--sample-rate", "1000", *unit], "line 3 holds 1"),
        ("mismatched lengths", "lengths.tdms", [], "differ in length (DE 3000, FE 2000"),
        ("mismatched rates", "rates.tdms", [], "differ in wf_increment"),
        ("wrong type", "fake.wav", unit, "cannot read fake.wav as a sound file"),
        ("wrong --format", "ok.wav", ["--format", "tdms"], "cannot read ok.wav as a TDMS"),
        ("unknown format", "junk.bin", [], "cannot tell the format"),
        ("no unit", "ok.wav", [], "does not state the unit"),
        ("unit of another quantity", "ok.tdms", ["--quantity", "displacement"],
         "a unit of displacement"),
        ("unknown unit", "ok.tdms", ["--unit", "furlong/s"], "unit='furlong/s'"),
        ("unknown channel", "ok.uff", ["--channel", "DE,XX"], "no channel XX"),
        ("variable for a non-mat", "ok.uff", ["--variable", "x"], "--variable applies"),
    ]


def test_malformed_files_are_one_line_errors(tmp_path, capsys):
    for name, file, extra, expected in _malformed(tmp_path):
        out = tmp_path / "out"
        rc = main(["import", str(tmp_path / file), *extra, "--out", str(out)])
        err = capsys.readouterr().err
        assert rc != 0, name
        assert err.startswith("ERROR: ") and err.count("\n") == 1, (name, err)
        assert expected in err, (name, err)
        assert "Traceback" not in err and not out.exists(), name


def test_detection_by_content_beats_the_extension(tmp_path):
    x = _signals()[:, :100]
    _tdms(tmp_path / "data.dat", x)
    assert detect_format(tmp_path / "data.dat")[0] is Format.TDMS
    _uff(tmp_path / "run.txt", x)
    assert detect_format(tmp_path / "run.txt") == (Format.UFF, "content")
    _csv(tmp_path / "x.tsv", x)
    assert detect_format(tmp_path / "x.tsv") == (Format.CSV, "extension .tsv")
    from scipy.io import savemat

    savemat(tmp_path / "12k_1_105.mat", {"X105_DE_time": x[0][:, None]})
    assert detect_format(tmp_path / "12k_1_105.mat")[0] is Format.CWRU
    assert detect_format(tmp_path / "12k_1_105.mat", variable="X105_DE_time")[0] is Format.MAT


def test_importers_do_not_import_rclpy():
    """Core: reading every format loads no ROS (the bag is written with rosbags/mcap)."""
    import subprocess
    import sys

    code = ("import sys, rotorcm.importers.formats as f, rotorcm.importers.bag, "
            "rotorcm.importers.uff, rotorcm.importers.tdms, rotorcm.importers.wav, "
            "rotorcm.importers.table, rotorcm.importers.matfile, rotorcm.bearing_catalog; "
            "print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
