"""``rotorcm trend``: a simulated month of inner-race waviness growth written by ``trend
add`` raises the alert and then the danger alarm on the days the levels cross (computed
here from the stored levels); resume, Dask, export, refusals."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest

from rotor_sim_node.recording import record_simulation
from rotorcm.apps.cli.main import main
from rotorcm.iso20816 import zone_limits
from rotorcm.signals import Quantity
from rotorcm.trend.store import TrendStore

DAY_NS = 86_400 * 10**9
T0_NS = 1_780_000_000 * 10**9
N_DAYS = 16
PMAX_END_M = 5e-6  # inner-race waviness at the last day (zone D at 2400 rpm, group 2 rigid)


@pytest.fixture(scope="module")
def month(tmp_path_factory):
    """One short bag per day, waviness ramped linearly from 0 (healthy) to PMAX_END_M."""
    d = tmp_path_factory.mktemp("month")
    for k in range(N_DAYS):
        record_simulation(d / f"day{k:02d}", overrides={
            "inner_waviness_pmax_m": PMAX_END_M * k / (N_DAYS - 1), "inner_waviness_order": 9,
            "shaft_speed_hz": 40.0, "eccentricity_m": 0.0}, duration_s=0.4,
            sample_rate_hz=4000, start_ns=T0_NS + k * DAY_NS, sensors=(Quantity.VELOCITY,))
    return d


def _first_persistent(values, limit, persistence):
    """Index of the window that completes ``persistence`` consecutive values above limit."""
    run = 0
    for k, v in enumerate(values):
        run = run + 1 if v > limit else 0
        if run >= persistence:
            return k
    return None


def test_degradation_month_raises_alert_then_danger_on_the_crossing_days(month, tmp_path,
                                                                           capsys):
    db = tmp_path / "trend.sqlite"
    assert main(["trend", "add", str(month), "--machine", "pump-7", "--db", str(db),
                 "--serial", "--no-progress"]) == 0
    assert f"added {N_DAYS} row(s)" in capsys.readouterr().out
    with TrendStore(db) as s:
        rows = s.rows("pump-7")
    assert len(rows) == N_DAYS
    days = [(r.time_ns - T0_NS) // DAY_NS for r in rows]
    assert days == list(range(N_DAYS))  # one row per day, stamped at the window's end
    v = [r.velocity_rms_mm_s for r in rows]
    assert v[-1] > 2 * v[0]  # the waviness raised the level
    lim = zone_limits("group2", "rigid")
    alert_k = _first_persistent(v, lim.bc_m_s * 1e3, 2)
    danger_k = _first_persistent(v, lim.cd_m_s * 1e3, 2)
    assert alert_k is not None and danger_k is not None and 0 < alert_k < danger_k
    assert main(["trend", "show", "--machine", "pump-7", "--db", str(db), "--json",
                 "--baseline-windows", "0", "--persistence", "2"]) == 0
    shown = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    alarms = [o["alarm"] for o in shown]
    assert alarms == (["normal"] * alert_k + ["alert"] * (danger_k - alert_k)
                      + ["danger"] * (N_DAYS - danger_k))
    first_alert = shown[alert_k]
    assert first_alert["alarm_explanation"].startswith(
        f"alert: velocity RMS {v[alert_k]:.3g} mm/s, alert 2.8 mm/s (absolute), rising")
    assert shown[danger_k]["zone"] == "D" and shown[0]["zone"] in ("A", "B")
    assert {"velocity_rms_mm_s", "zone", "top_fault", "hypotheses", "vc_levels",
            "family_levels", "shaft_hz", "overall"} <= set(shown[0])
    # resume: a second add skips every bag; the plot is written, then not overwritten
    assert main(["trend", "add", str(month), "--machine", "pump-7", "--db", str(db),
                 "--serial", "--no-progress"]) == 0
    assert "nothing to add" in capsys.readouterr().out
    png = tmp_path / "t.png"
    assert main(["trend", "show", "--machine", "pump-7", "--db", str(db), "--plot",
                 str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["trend", "show", "--machine", "pump-7", "--db", str(db), "--plot",
                 str(png)]) == 1
    assert "already exists" in capsys.readouterr().err
    out = tmp_path / "t.parquet"
    assert main(["trend", "export", "--machine", "pump-7", "--db", str(db), "-o",
                 str(out)]) == 0
    table = pq.read_table(out)
    assert table.num_rows == N_DAYS
    assert table.column("velocity_rms_mm_s").to_pylist() == pytest.approx(v)


def test_dask_add_skips_a_broken_bag_and_resumes(month, tmp_path, capsys):
    d = tmp_path / "bags"
    d.mkdir()
    for k in (0, N_DAYS - 1):
        (d / f"day{k:02d}").symlink_to(month / f"day{k:02d}")
    broken = d / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("not: a bag\n")
    db = tmp_path / "t.sqlite"
    assert main(["trend", "add", str(d), "--machine", "m", "--db", str(db), "--workers", "1",
                 "--no-progress"]) == 0
    cap = capsys.readouterr()
    assert "skipped" in cap.err and "broken" in cap.err
    assert "added 2 row(s) from 2 bag(s)" in cap.out and "1 worker(s)" in cap.out
    with TrendStore(db) as s:
        assert s.count("m") == 2


def test_refusals_are_one_line_errors(tmp_path, capsys):
    notes = tmp_path / "notes.sqlite"
    notes.write_text("precious")
    assert main(["trend", "show", "--machine", "m", "--db", str(notes)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and "not a rotorcm trend store" in err
    assert notes.read_text() == "precious"
    db = tmp_path / "t.sqlite"
    TrendStore(db).close()
    assert main(["trend", "show", "--machine", "other", "--db", str(db)]) == 1
    assert "no rows of machine 'other'" in capsys.readouterr().err
    assert main(["trend", "show", "--machine", "m", "--db", str(tmp_path / "none")]) == 1
    assert "trend store not found" in capsys.readouterr().err
    assert main(["trend", "add", str(tmp_path / "nobag"), "--machine", "m"]) == 1
    assert "bag not found" in capsys.readouterr().err


def test_window_s_cuts_a_bag_into_rows(tmp_path, capsys):
    """A 1.25 s bag with --window-s 0.4: three rows stamped at the windows' ends (the 0.05 s
    tail dropped), each of 0.4 s of the record."""
    bag = tmp_path / "long"
    record_simulation(bag, overrides={"shaft_speed_hz": 40.0, "eccentricity_m": 0.0},
                      duration_s=1.25, sample_rate_hz=4000, start_ns=T0_NS,
                      sensors=(Quantity.VELOCITY,))
    db = tmp_path / "t.sqlite"
    assert main(["trend", "add", str(bag), "--machine", "m", "--db", str(db),
                 "--window-s", "0.4", "--no-progress"]) == 0
    assert "added 3 row(s) from 1 bag(s)" in capsys.readouterr().out
    with TrendStore(db) as s:
        rows = s.rows("m")
    first = rows[0].time_ns - round(0.4e9)  # start of the record
    assert abs(first - T0_NS) < 10**6
    assert [r.time_ns - first for r in rows] == [round(k * 0.4e9) for k in (1, 2, 3)]
    assert len({r.source for r in rows}) == 1 and all(r.zone for r in rows)


def test_add_takes_a_bearing_file_or_designation_as_analyze_does(tmp_path, capsys):
    """--bearing of trend add is resolved as rotorcm analyze's (issue 19 item 5): a TOML
    file and a catalogue designation are taken, a malformed file is a one-line ERROR."""
    bag = tmp_path / "b"
    record_simulation(bag, overrides={"shaft_speed_hz": 40.0, "eccentricity_m": 0.0},
                      duration_s=1.25, sample_rate_hz=4000, start_ns=T0_NS,
                      sensors=(Quantity.VELOCITY,))
    f = tmp_path / "rig.toml"
    f.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 0.005969\n"
                 "pitch_diameter_m = 0.031623\n")
    db = tmp_path / "t.sqlite"
    for spec in (str(f), "6205"):
        assert main(["trend", "add", str(bag), "--machine", spec, "--db", str(db),
                     "--bearing", spec, "--no-progress"]) == 0
        assert "added 1 row(s) from 1 bag(s)" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[bearing]\nn_balls = 8\nball_diameter_m = 'big'\npitch_diameter_m = 0.03\n")
    assert main(["trend", "add", str(bag), "--machine", "m", "--db", str(db),
                 "--bearing", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and "ball_diameter_m" in err and err.count("\n") == 1


@pytest.mark.parametrize(("opts", "message"), [
    (["--serial", "--workers", "2"], "--serial runs in this process"),
    (["--serial", "--scheduler", "tcp://h:8786"], "--serial runs in this process"),
    (["--workers", "2", "--scheduler", "tcp://h:8786"], "an existing cluster (--scheduler)"),
    (["--workers", "0"], "--workers must be >= 1, got 0"),
])
def test_add_checks_executor_options_as_analyze_does(tmp_path, capsys, opts, message):
    """trend add refuses the executor-option conflicts that analyze DIR and study run refuse,
    with the same one-line message (rotorcm.apps.cli._engine), before any work starts."""
    db = tmp_path / "t.sqlite"
    assert main(["trend", "add", str(tmp_path), "--machine", "m", "--db", str(db), *opts]) != 0
    assert message in capsys.readouterr().err
    assert not db.exists()
