"""Trend store: one row per analysed window in an embedded SQLite file (stdlib, no ROS).

Table ``windows`` (schema version in ``PRAGMA user_version``, :data:`SCHEMA_VERSION`):

========================  =====================================================
``id``                    row id (insertion order)
``machine``               machine id
``time_ns``               end of the analysed window (ns since the epoch)
``shaft_hz``              shaft speed (Hz)
``velocity_rms_mm_s``     velocity r.m.s. in the ISO band, worst channel (mm/s)
``zone``                  ISO 20816 zone of the worst channel (A-D, "" unknown)
``iso_channel``           worst channel
``displacement_pp_um``    largest displacement peak-to-peak over channels (µm)
``acceleration_rms_m_s2`` largest acceleration r.m.s. (m/s^2)
``acceleration_peak_m_s2`` largest acceleration peak (m/s^2)
``crest_factor``          largest crest factor (-)
``kurtosis``              largest kurtosis (-)
``top_fault``             most likely hypothesis ("" = healthy or no verdict)
``top_confidence``        its confidence (0..1)
``top_severity``          its severity ("size", 0..1)
``hypotheses``            JSON list of ``{type, confidence, severity}``, most likely first
``overall``               JSON ``{CHANNEL: {velocity_rms_mm_s, ...}}`` (all channels)
``vc_levels``             JSON ``{q: amplitude}`` of the q·f_vc lines, analysis channel
``family_levels``         JSON ``{view: {family: dB}}`` of the envelope defect families
``no_verdict``            why the window got no fault verdict ("" = a verdict)
``source``                where the row came from (resolved bag path; "" live), v2
========================  =====================================================

Writes are transactions in WAL mode with ``synchronous=FULL``: a process killed while
writing loses at most the transaction in flight (:meth:`TrendStore.add` of one batch); every
committed row survives. Opening a file that is not a trend store (another SQLite database,
any other file, a newer schema) raises :class:`TrendStoreError` and leaves it untouched;
older schemas are migrated in place (:data:`MIGRATIONS`), each step in one transaction.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from rotorcm.errors import RotorcmError

__all__ = ["MIGRATIONS", "SCHEMA_VERSION", "TrendRow", "TrendStore", "TrendStoreError",
           "default_db_path", "rows_table"]

#: schema version 1 (the first release of the store)
_V1 = """
CREATE TABLE windows (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    machine TEXT NOT NULL,
    time_ns INTEGER NOT NULL,
    shaft_hz REAL,
    velocity_rms_mm_s REAL,
    zone TEXT NOT NULL DEFAULT '',
    iso_channel TEXT NOT NULL DEFAULT '',
    displacement_pp_um REAL,
    acceleration_rms_m_s2 REAL,
    acceleration_peak_m_s2 REAL,
    crest_factor REAL,
    kurtosis REAL,
    top_fault TEXT NOT NULL DEFAULT '',
    top_confidence REAL,
    top_severity REAL,
    hypotheses TEXT NOT NULL DEFAULT '[]',
    overall TEXT NOT NULL DEFAULT '{}',
    vc_levels TEXT NOT NULL DEFAULT '{}',
    family_levels TEXT NOT NULL DEFAULT '{}',
    no_verdict TEXT NOT NULL DEFAULT ''
);
CREATE INDEX windows_machine_time ON windows (machine, time_ns);
"""
#: v1 -> v2: where each row came from (resume of ``rotorcm trend add`` skips known bags)
_V2 = """
ALTER TABLE windows ADD COLUMN source TEXT NOT NULL DEFAULT '';
CREATE INDEX windows_machine_source ON windows (machine, source);
"""
#: ``MIGRATIONS[k]`` takes a store from version ``k`` to ``k + 1`` (0 = empty file)
MIGRATIONS: tuple[str, ...] = (_V1, _V2)
SCHEMA_VERSION = len(MIGRATIONS)
#: an application id in the SQLite header marks the file as a rotorcm trend store
APPLICATION_ID = 0x52434D54  # "RCMT"
_JSON = ("hypotheses", "overall", "vc_levels", "family_levels")


class TrendStoreError(RotorcmError):
    """The trend store cannot be opened or written (not a store, newer schema, I/O)."""


def default_db_path() -> Path:
    """``<user data dir>/rotorcm/trend.sqlite`` (platformdirs)."""
    import platformdirs

    return Path(platformdirs.user_data_dir("rotorcm", appauthor=False)) / "trend.sqlite"


@dataclass(frozen=True, slots=True)
class TrendRow:
    """One analysed window (see the module docstring for the fields and units)."""

    machine: str
    time_ns: int
    shaft_hz: float = math.nan
    velocity_rms_mm_s: float = math.nan
    zone: str = ""
    iso_channel: str = ""
    displacement_pp_um: float = math.nan
    acceleration_rms_m_s2: float = math.nan
    acceleration_peak_m_s2: float = math.nan
    crest_factor: float = math.nan
    kurtosis: float = math.nan
    top_fault: str = ""
    top_confidence: float = 0.0
    top_severity: float = 0.0
    hypotheses: list[dict[str, Any]] = field(default_factory=list)
    overall: dict[str, Any] = field(default_factory=dict)
    vc_levels: dict[str, Any] = field(default_factory=dict)
    family_levels: dict[str, Any] = field(default_factory=dict)
    no_verdict: str = ""
    source: str = ""

    @property
    def healthy(self) -> bool:
        """A fault verdict was given and no hypothesis is left."""
        return not self.top_fault and not self.no_verdict

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dict (NaN as None)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in asdict(self).items()}


_COLUMNS = tuple(f.name for f in fields(TrendRow))


def _db_value(name: str, v: Any) -> Any:
    if name in _JSON:
        return json.dumps(v, allow_nan=False, default=str)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _row(rec: sqlite3.Row) -> TrendRow:
    out: dict[str, Any] = {}
    for name in _COLUMNS:
        v = rec[name]
        if name in _JSON:
            v = json.loads(v)
        elif v is None:
            v = math.nan
        out[name] = v
    return TrendRow(**out)


class TrendStore:
    """An open trend store (a context manager; :meth:`close` when done).

    Parameters
    ----------
    path : str or Path
        SQLite file; created (with its directory) when missing, migrated when older.
    timeout_s : float
        How long a write waits for another writer's lock (s).

    Raises
    ------
    TrendStoreError
        Not a trend store, a newer schema, or the file cannot be opened.
    """

    def __init__(self, path: str | os.PathLike[str], *, timeout_s: float = 30.0) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            msg = f"trend store {self.path} is a directory"
            raise TrendStoreError(msg)
        fresh = not self.path.exists() or self.path.stat().st_size == 0
        if fresh:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            # one thread at a time (the node writes from its analysis thread)
            self._db = sqlite3.connect(self.path, timeout=timeout_s, isolation_level=None,
                                       check_same_thread=False)
            self._db.row_factory = sqlite3.Row
            version, app = self._header()
        except sqlite3.DatabaseError as exc:
            msg = f"{self.path} is not a rotorcm trend store (SQLite: {exc}); left untouched"
            raise TrendStoreError(msg) from None
        if not fresh and app != APPLICATION_ID:
            self._db.close()
            msg = (f"{self.path} is not a rotorcm trend store (another file or database); "
                   "left untouched: give another --db")
            raise TrendStoreError(msg)
        if version > SCHEMA_VERSION:
            self._db.close()
            msg = (f"trend store {self.path} has schema version {version}, newer than this "
                   f"rotorcm's {SCHEMA_VERSION}: upgrade rotorcm")
            raise TrendStoreError(msg)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._migrate(version)

    def _header(self) -> tuple[int, int]:
        version = int(self._db.execute("PRAGMA user_version").fetchone()[0])
        app = int(self._db.execute("PRAGMA application_id").fetchone()[0])
        return version, app

    def _migrate(self, version: int) -> None:
        """Apply :data:`MIGRATIONS` from ``version`` on, one transaction per step."""
        for k in range(version, SCHEMA_VERSION):
            self._db.execute("BEGIN IMMEDIATE")
            try:
                if int(self._db.execute("PRAGMA user_version").fetchone()[0]) != k:
                    self._db.execute("ROLLBACK")  # another process migrated meanwhile
                    continue
                for stmt in MIGRATIONS[k].split(";"):
                    if stmt.strip():
                        self._db.execute(stmt)
                self._db.execute(f"PRAGMA application_id={APPLICATION_ID}")
                self._db.execute(f"PRAGMA user_version={k + 1}")
                self._db.execute("COMMIT")
            except BaseException:
                self._db.execute("ROLLBACK")
                raise

    @property
    def schema_version(self) -> int:
        """Schema version of the open file."""
        return self._header()[0]

    def add(self, rows: Iterable[TrendRow]) -> int:
        """Append ``rows`` in one transaction (all or none); returns how many.

        Raises
        ------
        TrendStoreError
            The write failed (disk full, locked beyond the timeout, read-only file); nothing
            of the batch was written.
        """
        batch = list(rows)
        if not batch:
            return 0
        cols = ", ".join(_COLUMNS)
        marks = ", ".join("?" * len(_COLUMNS))
        values = [tuple(_db_value(c, getattr(r, c)) for c in _COLUMNS) for r in batch]
        try:
            with self._db:
                self._db.execute("BEGIN IMMEDIATE")
                self._db.executemany(f"INSERT INTO windows ({cols}) VALUES ({marks})", values)
        except sqlite3.Error as exc:
            msg = f"cannot write to trend store {self.path}: {exc}"
            raise TrendStoreError(msg) from None
        return len(batch)

    def rows(self, machine: str, *, since_ns: int | None = None) -> list[TrendRow]:
        """Rows of ``machine`` in time order (then insertion order)."""
        q = "SELECT * FROM windows WHERE machine = ?"
        args: list[Any] = [machine]
        if since_ns is not None:
            q += " AND time_ns >= ?"
            args.append(since_ns)
        return [_row(r) for r in self._db.execute(q + " ORDER BY time_ns, id", args)]

    def machines(self) -> list[str]:
        """Machine ids present, sorted."""
        return [r[0] for r in self._db.execute(
            "SELECT DISTINCT machine FROM windows ORDER BY machine")]

    def sources(self, machine: str) -> set[str]:
        """The ``source`` values of ``machine``'s rows."""
        return {r[0] for r in self._db.execute(
            "SELECT DISTINCT source FROM windows WHERE machine = ?", (machine,))}

    def count(self, machine: str | None = None) -> int:
        """Rows in the store (of ``machine``)."""
        if machine is None:
            return int(self._db.execute("SELECT COUNT(*) FROM windows").fetchone()[0])
        return int(self._db.execute("SELECT COUNT(*) FROM windows WHERE machine = ?",
                                    (machine,)).fetchone()[0])

    def close(self) -> None:
        """Close the connection."""
        self._db.close()

    def __enter__(self) -> TrendStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def rows_table(rows: Sequence[TrendRow]) -> Any:
    """A ``pyarrow.Table`` of ``rows`` (JSON columns as JSON text)."""
    import pyarrow as pa

    cols: dict[str, list[Any]] = {c: [] for c in _COLUMNS}
    for r in rows:
        for c in _COLUMNS:
            v = getattr(r, c)
            cols[c].append(json.dumps(v, default=str) if c in _JSON else v)
    return pa.table(cols)
