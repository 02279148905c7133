"""Results of a study: one Parquet dataset, one part file per task, written incrementally.

Layout of ``<output>/``::

    _common_metadata        Arrow schema + metadata (study file, digest, rotorcm version and
                            source revision: the git commit, ``+dirty`` with local changes)
    _study.yaml             the study file as written (for people)
    part-00000000.parquet   rows of task 0 (every point of the task), with the same metadata
    part-00000001.parquet   ...

Each part is written to a hidden temporary file and renamed into place, so a part either
holds all points of its task or does not exist: an interrupted study loses at most the tasks
in flight, and ``--resume`` recomputes exactly the tasks (hence points) without a part. The
client writes every part, so workers of a remote cluster need no shared file system.

``pyarrow.dataset.dataset(output)`` (and pandas / polars / DuckDB) read the directory as one
table; files starting with ``_`` or ``.`` are ignored by those readers.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from rotorcm import __version__
from rotorcm.apps.study.errors import StudyResultsError
from rotorcm.apps.study.evaluate import result_schema
from rotorcm.apps.study.spec import StudySpec, parse_study
from rotorcm.provenance import source_revision

__all__ = ["META_DIGEST", "META_REVISION", "META_STUDY", "META_VERSION", "ResultStore",
           "read_results", "read_study", "same_numbers"]

META_STUDY = "rotorcm.study"
META_DIGEST = "rotorcm.study_digest"
META_VERSION = "rotorcm.version"
META_REVISION = "rotorcm.source_revision"
_META_CANONICAL = "rotorcm.study_canonical"
_META_SHAPE = "rotorcm.study_shape"
_PART = re.compile(r"^part-(\d{8})\.parquet$")


def _part_name(task_id: int) -> str:
    return f"part-{task_id:08d}.parquet"


class ResultStore:
    """Writer of the results dataset of one study.

    Parameters
    ----------
    spec : StudySpec
        The study (its ``output`` is the dataset directory).
    resume : bool
        Continue an existing dataset of the same study (else the directory must not hold
        results).

    Raises
    ------
    StudyResultsError
        Results exist and ``resume`` is False, or they belong to another study.
    """

    def __init__(self, spec: StudySpec, *, resume: bool) -> None:
        self.spec = spec
        self.path = Path(spec.output)
        meta = {META_STUDY: spec.source_text, META_DIGEST: spec.digest,
                META_VERSION: __version__, META_REVISION: source_revision(),
                _META_CANONICAL: json.dumps(spec.canonical(), sort_keys=True),
                _META_SHAPE: json.dumps(list(spec.shape))}
        self.schema = result_schema(spec).with_metadata(meta)
        self._done = self._open(resume)

    def _open(self, resume: bool) -> set[int]:
        common = self.path / "_common_metadata"
        if self.path.exists() and not self.path.is_dir():
            msg = f"results path {self.path} exists and is not a directory"
            raise StudyResultsError(msg)
        if common.exists():
            if not resume:
                msg = (f"results already exist at {self.path}; use --resume to compute only "
                       "the missing points, or choose another output")
                raise StudyResultsError(msg)
            md = pq.read_schema(common).metadata or {}
            digest = md.get(META_DIGEST.encode(), b"").decode()
            if digest != self.spec.digest:
                msg = (f"results at {self.path} were written by a different study (digest "
                       f"{digest[:12]} ≠ {self.spec.digest[:12]}); resume only with the same "
                       "study file, or choose another output")
                raise StudyResultsError(msg)
        elif self.path.is_dir() and any(_PART.match(p.name) for p in self.path.iterdir()):
            msg = f"{self.path} holds part files but no _common_metadata; not a study dataset"
            raise StudyResultsError(msg)
        self.path.mkdir(parents=True, exist_ok=True)
        for tmp in self.path.glob(".part-*.tmp"):
            tmp.unlink()
        if not common.exists():
            pq.write_metadata(self.schema, common)
            (self.path / "_study.yaml").write_text(self.spec.source_text, encoding="utf-8")
        return self._scan()

    def _scan(self) -> set[int]:
        done: set[int] = set()
        for p in self.path.iterdir():
            m = _PART.match(p.name)
            if not m:
                continue
            tid = int(m.group(1))
            expected = len(self.spec.task_points(tid)) if tid < self.spec.n_tasks else -1
            try:
                rows = pq.read_metadata(p).num_rows
            except (OSError, pa.ArrowException):
                rows = -2
            if rows == expected:
                done.add(tid)
            else:  # unreadable or foreign: recompute the task
                p.unlink()
        return done

    @property
    def done_tasks(self) -> frozenset[int]:
        """Tasks whose part file exists (complete)."""
        return frozenset(self._done)

    def write_task(self, task_id: int, rows: list[dict[str, Any]]) -> Path:
        """Write the rows of one task atomically (replaces a previous part of that task).

        Raises
        ------
        StudyResultsError
            The rows are not exactly the task's points.
        """
        points = list(self.spec.task_points(task_id))
        got = [int(r["point_id"]) for r in rows]
        if got != points:
            msg = f"task {task_id}: rows for points {got} instead of {points}"
            raise StudyResultsError(msg)
        table = pa.Table.from_pylist(rows, schema=self.schema)
        final = self.path / _part_name(task_id)
        tmp = self.path / f".{final.name}.{os.getpid()}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, final)
        self._done.add(task_id)
        return final


def _metadata(path: Path) -> dict[bytes, bytes]:
    common = Path(path) / "_common_metadata"
    if not common.exists():
        msg = f"{path} is not a study results dataset (no _common_metadata)"
        raise StudyResultsError(msg)
    return pq.read_schema(common).metadata or {}


def read_study(path: str | Path) -> StudySpec:
    """The study that wrote the dataset at ``path`` (its ``output`` set to ``path``).

    Raises
    ------
    StudyResultsError
        Not a study dataset.
    """
    md = _metadata(Path(path))
    text = md.get(META_STUDY.encode(), b"").decode()
    spec = parse_study(text, source=f"{path}/_common_metadata")
    return replace(spec, output=Path(path).resolve())


def read_results(path: str | Path, *, complete: bool = False) -> pa.Table:
    """All rows of the dataset at ``path``, sorted by ``point_id``.

    Parameters
    ----------
    path : str or Path
        Dataset directory.
    complete : bool
        Require every point of the study.

    Returns
    -------
    pyarrow.Table
        With the study metadata on its schema.

    Raises
    ------
    StudyResultsError
        Not a study dataset, a point present twice, or (``complete``) points missing.
    """
    p = Path(path)
    md = _metadata(p)
    parts = sorted(q for q in p.iterdir() if _PART.match(q.name))
    schema = pq.read_schema(p / "_common_metadata")
    tables = [pq.read_table(q, schema=schema) for q in parts]
    table = pa.concat_tables(tables) if tables else schema.empty_table()
    table = table.sort_by("point_id").replace_schema_metadata(md)
    ids = table.column("point_id").to_numpy()
    if ids.size > 1 and (ids[1:] == ids[:-1]).any():
        msg = f"{p}: duplicated points in the dataset"
        raise StudyResultsError(msg)
    if complete:
        n = math.prod(json.loads(md[_META_SHAPE.encode()]))
        if ids.size != n:
            msg = f"{p}: {ids.size} of {n} points present; run the study with --resume"
            raise StudyResultsError(msg)
    return table


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


def same_numbers(a: pa.Table, b: pa.Table) -> bool:
    """True when two result tables hold bit-identical values (NaN equals NaN).

    The wall-clock columns (:data:`rotorcm.apps.study.evaluate.TIMING_COLUMNS`) are ignored; rows
    are compared in ``point_id`` order.
    """
    from rotorcm.apps.study.evaluate import TIMING_COLUMNS

    cols_a = [c for c in a.column_names if c not in TIMING_COLUMNS]
    cols_b = [c for c in b.column_names if c not in TIMING_COLUMNS]
    if cols_a != cols_b or a.num_rows != b.num_rows:
        return False
    a, b = a.sort_by("point_id"), b.sort_by("point_id")
    return all(_same(a.column(c).to_pylist(), b.column(c).to_pylist()) for c in cols_a)
