"""Reports of two simulated bags (healthy, inner-race waviness) and one measured CWRU record.

Physics checked through the report's peak table:

- perfect bearing, balanced rotor, 1000 rpm, γ0 = 20 µm: the lines are the VC harmonics
  ``k·f_vc``, f_vc = 3.0846 f_s = 51.41 Hz (docs/model.md §8 checks 4 and 14);
- inner-race waviness N = 9, Pmax = 1 µm: the dominant non-VC line is BPFI + f_s =
  5.9154 f_s = 98.59 Hz (docs/model.md §8 check 16);
- CWRU 105 (inner-race fault 0.007", 0 hp, 1797 rpm, drive-end SKF 6205): BPFI =
  5.4152 f_s = 162.2 Hz in the envelope spectrum (Smith & Randall 2015, Table 2).

The bags come from ``rotorcm simulate`` (6 s at 2 kHz) and ``rotorcm import`` (the whole
10 s record at 12 kHz).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

from rotorcm.apps.cli.main import main
from rotorcm.apps.report import ReportOptions, make_report
from rotorcm.apps.report.build import Probe
from rotorcm.paths import shared_dir

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
CWRU_IR = shared_dir() / "data" / "cwru" / "12k_Drive_End_IR007_0_105.mat"
ALL_FIGURES = ("time_history", "spectrum", "orbit", "poincare", "phase_portraits",
               "log_spectrum", "envelope", "full_spectrum", "waterfall")
#: figures that need an x–y displacement pair (and a keyphasor for the section)
XY_FIGURES = ("orbit", "poincare", "phase_portraits", "full_spectrum")


def _simulate(out: Path, *sets: str) -> Path:
    args = ["simulate", "--preset", "jis6306", "--set", "eccentricity_m=0", "--duration", "6",
            "--discard", "1", "--sample-rate", "2000", "--start-ns", "1700000000000000000",
            "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 0
    return out


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, object]]:
    """Three bags made by `rotorcm simulate` / `rotorcm import`, reported once."""
    root = tmp_path_factory.mktemp("report")
    bags = {
        "healthy": _simulate(root / "healthy"),
        "inner_waviness": _simulate(root / "inner_waviness", "inner_waviness_pmax_m=1e-6",
                                    "inner_waviness_order=9"),
    }
    if CWRU_IR.is_file():
        assert main(["import", str(CWRU_IR), "--out", str(root / "cwru_ir")]) == 0
        bags["cwru_ir"] = root / "cwru_ir"
    out = {}
    for name, bag in bags.items():
        rep = make_report(bag, root / f"out_{name}", ReportOptions(probe=Probe.DISC))
        out[name] = (root / f"out_{name}", rep)
    return out


def _check_png(path: Path) -> tuple[int, int]:
    raw = path.read_bytes()
    assert raw[:8] == PNG_MAGIC, f"{path.name} is not a PNG"
    img = mpimg.imread(path)
    h, w = img.shape[:2]
    assert 300 <= w <= 2400 and 250 <= h <= 2400, f"{path.name}: odd size {w}x{h}"
    assert 5_000 < len(raw) < 600_000, f"{path.name}: {len(raw)} bytes"
    assert float(np.std(img[..., :3])) > 0.01, f"{path.name} is blank"
    return w, h


@pytest.mark.parametrize("name", ["healthy", "inner_waviness"])
def test_simulated_report_has_every_figure(reports, name):
    """A simulated bag (x–y probes, keyphasor) gets all nine figures, all referenced."""
    out, rep = reports[name]
    html = (out / "report.html").read_text(encoding="utf-8")
    assert [f.key for f in rep.figures] == list(ALL_FIGURES)
    for f in rep.figures:
        assert f.file is not None, f"{f.key} not drawn: {f.reason}"
        _check_png(out / f.file)
        assert f"src='{f.file}'" in html
    srcs = set(re.findall(r"<img src='([^']+)'", html))
    assert srcs == {f"{k}.png" for k in ALL_FIGURES}


def test_healthy_peak_table_holds_vc_harmonics(reports):
    """Perfect bearing: VC at 3.0846 f_s is in the table, and the top lines are k·VC."""
    out, rep = reports["healthy"]
    fs = rep.summary["shaft_hz"]
    assert fs == pytest.approx(1000 / 60, rel=1e-3)
    amp = [p for p in rep.peaks if p["spectrum"] == "amplitude"]
    vc = [p for p in amp if p["label"] == "VC"]
    assert vc and vc[0]["order"] == pytest.approx(3.0846, abs=0.01)
    assert vc[0]["freq_hz"] == pytest.approx(51.41, abs=0.2)
    top4 = sorted(amp, key=lambda p: -p["amplitude"])[:4]
    assert {p["label"] for p in top4} == {"VC", "2VC", "3VC", "4VC"}
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "<td>VC</td>" in html
    assert rep.diagnosis is not None and rep.diagnosis["faults"] == []
    assert "healthy" in html


def test_inner_waviness_report_shows_bpfi_plus_1x_and_a_hypothesis(reports):
    """N = 9 inner-race waviness: strongest non-VC line BPFI + 1X (5.9154 f_s) is listed,
    and the diagnosis table names inner-race waviness with its evidence."""
    out, rep = reports["inner_waviness"]
    amp = [p for p in rep.peaks if p["spectrum"] == "amplitude"]
    non_vc = [p for p in sorted(amp, key=lambda p: -p["amplitude"])
              if not re.fullmatch(r"\d*VC", str(p["label"]))]
    assert non_vc[0]["label"] == "BPFI+1X"
    assert non_vc[0]["order"] == pytest.approx(5.9154, abs=0.01)
    types = [h["type"] for h in rep.diagnosis["faults"]]
    assert "inner_race_waviness" in types
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "inner race waviness" in html and "evidence" in html
    assert "inner_waviness_order" in html  # simulation parameters are printed


def test_measured_record_report(reports):
    """CWRU inner-race record: BPFI in the envelope peak table, the four x–y figures are
    not drawn and the HTML says why, the import metadata is shown."""
    if "cwru_ir" not in reports:
        pytest.skip(f"CWRU record not available: {CWRU_IR}")
    out, rep = reports["cwru_ir"]
    assert rep.summary["shaft_rpm"] == pytest.approx(1797.0)
    env = [p for p in rep.peaks if p["spectrum"] == "envelope"]
    bpfi = [p for p in env if p["label"] == "BPFI"]
    assert bpfi and bpfi[0]["freq_hz"] == pytest.approx(5.4152 * 1797 / 60, rel=0.02)
    drawn = {f.key for f in rep.figures if f.file}
    assert drawn == set(ALL_FIGURES) - set(XY_FIGURES)
    html = (out / "report.html").read_text(encoding="utf-8")
    for f in rep.figures:
        if f.file:
            _check_png(out / f.file)
            assert f"src='{f.file}'" in html
        else:
            assert f.key in XY_FIGURES and "acceleration channel(s) (DE" in str(f.reason)
    assert html.count("Not drawn:") == len(XY_FIGURES)
    assert "keyphasor" in html
    assert "rotorcm.import" in html and "12k_Drive_End_IR007_0_105.mat" in html
    assert "inner race defect" in html


def test_report_json_matches(reports):
    """report.json repeats the figure list and diagnosis of the HTML report."""
    out, rep = reports["healthy"]
    d = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert [f["key"] for f in d["figures"]] == list(ALL_FIGURES)
    assert d["diagnosis"] == json.loads(json.dumps(rep.diagnosis))


def test_journal_probe_and_channel_option(reports, tmp_path):
    """--probe journal_l draws the journal orbit; --channel picks the analysed channel."""
    bag = reports["healthy"][1].summary["bag"]
    rep = make_report(bag, tmp_path, ReportOptions(probe=Probe.JOURNAL_L,
                                                   channel="journal_l_y"))
    assert rep.summary["channel"] == "journal_l_y" and rep.summary["probe"] == "journal_l"
    assert all(f.file for f in rep.figures)


def test_diagnosis_is_the_one_of_rotorcm_analyze(reports, capsys):
    """The report's diagnosis equals `rotorcm analyze BAG --json` on the same channel."""
    _, rep = reports["inner_waviness"]
    capsys.readouterr()
    assert main(["analyze", rep.summary["bag"], "--json", "--channel", "disc_x"]) == 0
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(rep.diagnosis))


def _without_custom_data(bag: Path, out: Path) -> Path:
    """The records of ``bag`` in a new bag with no custom_data (a "measured" copy: no
    simulator parameters, so no machine model)."""
    from rotorcm.apps.report.data import load_bag
    from rotorcm.apps.report.samples import write_records_bag

    data = load_bag(bag)
    blocks = {r.topic: r.block for r in data.records.values()}
    return write_records_bag(out, blocks, data.shaft, custom_data={})


def test_fit_report_overlays_measured_and_best_fit_spectra(reports, tmp_path):
    """--fit (issue 16 item 3): the inner-race waviness hypothesis is sized (Pmax 1 µm
    simulated; 30 % allows the 2 kHz record's few lines), its overlay figure is drawn and
    linked, the diagnosis table gives the size with its interval and misfit."""
    bag = reports["inner_waviness"][1].summary["bag"]
    rep = make_report(bag, tmp_path, ReportOptions(probe=Probe.DISC, fit=True))
    keys = [f.key for f in rep.figures]
    assert keys[:len(ALL_FIGURES)] == list(ALL_FIGURES)
    fit = {f.key: f for f in rep.figures[len(ALL_FIGURES):]}
    assert "fit_inner_race_waviness" in fit, fit
    entry = fit["fit_inner_race_waviness"]
    assert entry.file == "fit_inner_race_waviness.png", entry.reason
    _check_png(tmp_path / entry.file)
    item = next(h for h in rep.diagnosis["faults"] if h["type"] == "inner_race_waviness")
    assert item["size"]["parameter"] == "inner_waviness_pmax_m"
    assert item["size"]["value"] == pytest.approx(1e-6, rel=0.3)
    assert item["size"]["low"] <= item["size"]["value"] <= item["size"]["high"]
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "size (model fit, 90 % interval)" in html
    assert item["size_text"] in html and f"src='{entry.file}'" in html
    saved = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert saved["diagnosis"] == json.loads(json.dumps(rep.diagnosis))


def test_fit_report_without_machine_model_says_why(reports, tmp_path):
    """The same records without simulator parameters: no overlay, the figure entry and the
    notes give the reason (no model is assumed)."""
    bag = _without_custom_data(Path(reports["inner_waviness"][1].summary["bag"]),
                               tmp_path / "measured")
    rep = make_report(bag, tmp_path / "out", ReportOptions(probe=Probe.DISC, fit=True))
    assert rep.diagnosis is not None and rep.diagnosis["faults"]
    (entry,) = rep.figures[len(ALL_FIGURES):]
    assert entry.key == "fit" and entry.file is None
    assert "no machine model" in str(entry.reason)
    assert any("no machine model" in n for n in rep.notes)
    assert all("size" not in h for h in rep.diagnosis["faults"])
    assert not list((tmp_path / "out").glob("fit_*.png"))
    html = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "Not drawn: fit skipped: no machine model" in html
