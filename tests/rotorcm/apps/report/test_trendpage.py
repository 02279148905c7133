"""``rotorcm report --trend-db``: the trend page shows every window with its zone and alarm
state, and the figure is written; refusals."""

from __future__ import annotations

from rotorcm.apps.cli.main import main
from rotorcm.trend.store import TrendRow, TrendStore

DAY_NS = 86_400 * 10**9


def _store(path, values):
    with TrendStore(path) as s:
        s.add([TrendRow(machine="fan", time_ns=(1_780_000_000 + k * 86_400) * 10**9,
                        shaft_hz=25.0, velocity_rms_mm_s=v, zone="?", displacement_pp_um=10.0)
               for k, v in enumerate(values)])


def test_trend_page_marks_alert_and_danger_windows(tmp_path, capsys):
    db = tmp_path / "t.sqlite"
    values = [1.0, 1.1, 3.0, 3.1, 5.0, 5.2]  # group 2 rigid: alert 2.8, danger 4.5 mm/s
    _store(db, values)
    out = tmp_path / "rep"
    assert main(["report", "--trend-db", str(db), "--machine", "fan", "-o", str(out),
                 "--baseline-windows", "0", "--persistence", "2"]) == 0
    assert "trend.html" in capsys.readouterr().out
    html = (out / "trend.html").read_text()
    assert html.count("<tr class='normal'>") == 3  # the first window beyond waits (persistence)
    assert html.count("<tr class='alert'>") == 2
    assert html.count("<tr class='danger'>") == 1
    assert "danger: velocity RMS 5.2 mm/s, danger 4.5 mm/s (absolute)" in html
    assert "B/C 2.8, C/D 4.5 mm/s" in html and "ISO 20816-3" in html
    assert (out / "trend.png").read_bytes()[:4] == b"\x89PNG"


def test_trend_page_refusals(tmp_path, capsys):
    db = tmp_path / "t.sqlite"
    _store(db, [1.0])
    assert main(["report", "--trend-db", str(db), "-o", str(tmp_path / "r")]) == 1
    assert "--trend-db needs --machine" in capsys.readouterr().err
    assert main(["report", "--trend-db", str(db), "--machine", "pump", "-o",
                 str(tmp_path / "r")]) == 1
    assert "no rows of machine 'pump'" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()  # the directory this failed run created is gone
    assert main(["report", "-o", str(tmp_path / "r")]) == 1
    assert "give a BAG" in capsys.readouterr().err
