"""Trend store: round trip, schema migration, foreign files untouched, atomic batches, and
every committed row survives a SIGKILL of the writing process."""

from __future__ import annotations

import math
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap

import pytest

from rotorcm.trend.store import (
    MIGRATIONS,
    SCHEMA_VERSION,
    TrendRow,
    TrendStore,
    TrendStoreError,
    default_db_path,
    rows_table,
)


def _row(k: int, machine: str = "m1") -> TrendRow:
    return TrendRow(machine=machine, time_ns=1_700_000_000_000_000_000 + k * 86_400 * 10**9,
                    shaft_hz=40.0, velocity_rms_mm_s=1.0 + 0.1 * k, zone="B",
                    iso_channel="disc_y", displacement_pp_um=12.5,
                    top_fault="inner_race_waviness" if k % 2 else "", top_confidence=0.7,
                    top_severity=0.2,
                    hypotheses=[{"type": "inner_race_waviness", "confidence": 0.7,
                                 "severity": 0.2}],
                    overall={"disc_y": {"velocity_rms_mm_s": 1.0, "displacement_pp_um": None}},
                    vc_levels={"1": 1e-7}, family_levels={"raw": {"BPFO": 3.5}},
                    source=f"bag{k}")


def test_round_trip_in_time_order(tmp_path):
    db = tmp_path / "sub" / "t.sqlite"
    with TrendStore(db) as s:
        assert s.schema_version == SCHEMA_VERSION
        assert s.add([_row(3), _row(1), _row(2, "m2")]) == 3
        got = s.rows("m1")
        assert [r.source for r in got] == ["bag1", "bag3"]
        assert got[0] == _row(1)
        assert s.machines() == ["m1", "m2"] and s.sources("m1") == {"bag1", "bag3"}
        assert s.count() == 3 and s.count("m2") == 1
        assert s.rows("m1", since_ns=_row(2).time_ns) == [_row(3)]
    with TrendStore(db) as s:  # reopened: same rows, NaN kept as NaN
        s.add([TrendRow(machine="m3", time_ns=5)])
        (r,) = s.rows("m3")
        assert math.isnan(r.velocity_rms_mm_s) and r.as_dict()["velocity_rms_mm_s"] is None
        assert r.healthy and not _row(1).healthy


def test_migration_from_version_1_keeps_rows(tmp_path):
    db = tmp_path / "v1.sqlite"
    con = sqlite3.connect(db)
    con.executescript(MIGRATIONS[0])
    con.execute("PRAGMA application_id=0x52434D54")
    con.execute("PRAGMA user_version=1")
    con.execute("INSERT INTO windows (machine, time_ns, velocity_rms_mm_s, zone) "
                "VALUES ('old', 7, 2.5, 'B')")
    con.commit()
    con.close()
    with TrendStore(db) as s:
        assert s.schema_version == SCHEMA_VERSION == 2
        (r,) = s.rows("old")
        assert r.velocity_rms_mm_s == 2.5 and r.zone == "B" and r.source == ""
        s.add([_row(1, "old")])
        assert s.sources("old") == {"", "bag1"}


def test_foreign_files_are_refused_and_left_untouched(tmp_path):
    text = tmp_path / "notes.txt"
    text.write_text("my notes\n" * 100)
    with pytest.raises(TrendStoreError, match="not a rotorcm trend store"):
        TrendStore(text)
    assert text.read_text() == "my notes\n" * 100
    other = tmp_path / "other.sqlite"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE mine (x)")
    con.commit()
    con.close()
    before = other.read_bytes()
    with pytest.raises(TrendStoreError, match="another file or database"):
        TrendStore(other)
    assert other.read_bytes() == before
    newer = tmp_path / "newer.sqlite"
    TrendStore(newer).close()
    con = sqlite3.connect(newer)
    con.execute(f"PRAGMA user_version={SCHEMA_VERSION + 1}")
    con.commit()
    con.close()
    with pytest.raises(TrendStoreError, match="newer"):
        TrendStore(newer)
    with pytest.raises(TrendStoreError, match="directory"):
        TrendStore(tmp_path)


def test_a_failing_batch_writes_nothing(tmp_path):
    with TrendStore(tmp_path / "t.sqlite") as s:
        s.add([_row(1)])
        bad = TrendRow(machine=None, time_ns=2)  # type: ignore[arg-type]  # NOT NULL
        with pytest.raises(TrendStoreError, match="cannot write"):
            s.add([_row(2), bad])
        assert s.count() == 1


def test_default_path_is_under_the_user_data_dir(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    assert default_db_path() == tmp_path / "rotorcm" / "trend.sqlite"


def test_parquet_table_has_every_column(tmp_path):
    t = rows_table([_row(1), _row(2)])
    assert t.num_rows == 2 and "velocity_rms_mm_s" in t.column_names
    assert t.column("source").to_pylist() == ["bag1", "bag2"]


_WRITER = textwrap.dedent("""
    import sys
    from rotorcm.trend.store import TrendRow, TrendStore
    s = TrendStore(sys.argv[1])
    k = 0
    while True:
        s.add([TrendRow(machine="m", time_ns=k, velocity_rms_mm_s=float(k), source=str(k))])
        print(k + 1, flush=True)  # rows committed so far
        k += 1
""")


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")
def test_sigkill_of_a_writer_loses_no_committed_row(tmp_path):
    db = tmp_path / "kill.sqlite"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    child = subprocess.Popen([sys.executable, "-c", _WRITER, str(db)], stdout=subprocess.PIPE,
                             text=True, env=env)
    assert child.stdout is not None
    committed = 0
    for line in child.stdout:
        committed = int(line)
        if committed >= 200:
            break
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    con.close()
    with TrendStore(db) as s:
        rows = s.rows("m")
    # every row reported committed is there, each whole, in order (at most one more that
    # committed between the last report and the kill)
    assert committed <= len(rows) <= committed + 2
    assert [r.velocity_rms_mm_s for r in rows] == [float(k) for k in range(len(rows))]
