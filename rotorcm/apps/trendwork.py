"""Trend rows of bags: analyse a bag window by window (``rotorcm trend add``), serially or
on the study engine's Dask cluster (:mod:`rotorcm.apps.study.engine`).

A bag's record (every vibration quantity, fused as ``rotorcm analyze`` does) is cut into
consecutive windows of ``window_s`` (default: the whole record is one window; a shorter
tail is dropped); each window is analysed like ``rotorcm analyze`` (bearing from
``--bearing`` or the bag's custom_data, default Welch segment) and gives one
:class:`~rotorcm.trend.store.TrendRow` stamped at the window's end. A bag that cannot be
read or analysed is skipped with its reason (:class:`BagOutcome`), never ending the run.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from rotorcm.errors import RotorcmError
from rotorcm.trend.store import TrendRow

__all__ = ["BagOutcome", "TrendJob", "bag_files", "evaluate_job", "rows_of_bag"]


@dataclass(frozen=True, slots=True)
class TrendJob:
    """What to analyse: a bag, the machine it belongs to and the analysis options."""

    bag: str
    machine: str
    bearing: str | None = None
    rpm: float | None = None
    window_s: float | None = None
    machine_group: str = "group2"
    foundation: str = "rigid"


@dataclass(frozen=True, slots=True)
class BagOutcome:
    """Rows of one bag, the notes of its analysis, or why it was skipped."""

    bag: str
    rows: list[TrendRow] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    error: str = ""


def bag_source(path: str | os.PathLike[str]) -> str:
    """The ``source`` of a bag's rows: its resolved path."""
    return str(Path(path).resolve())


def bag_files(directory: str | os.PathLike[str]) -> list[str]:
    """Bags directly under ``directory`` (bag directories with ``metadata.yaml`` or an
    ``.mcap`` file, and loose ``.mcap`` files), sorted by name."""
    out = []
    for p in sorted(Path(directory).iterdir()):
        if p.is_dir() and ((p / "metadata.yaml").is_file() or any(p.glob("*.mcap"))):
            out.append(str(p))
        elif p.is_file() and p.suffix == ".mcap":
            out.append(str(p))
    return out


def _slice(block: Any, t0_ns: int, t1_ns: int) -> Any:
    """Samples of ``block`` with stamps in [t0, t1)."""
    fs = block.sample_rate_hz
    i0 = max(0, math.ceil((t0_ns - block.stamp_ns) * 1e-9 * fs - 1e-6))
    i1 = min(block.n_samples, math.ceil((t1_ns - block.stamp_ns) * 1e-9 * fs - 1e-6))
    return replace(block, stamp_ns=int(block.stamp_ns + round(i0 / fs * 1e9)),
                   first_sample_index=block.first_sample_index + i0,
                   samples=block.samples[:, i0:i1])


def _windows(records: list[Any], window_s: float | None) -> list[tuple[int, int]]:
    """``[(t0_ns, t1_ns)]`` of the windows common to every record."""
    start = max(r.block.stamp_ns for r in records)
    end = min(r.block.stamp_ns + round(r.block.duration_s * 1e9) for r in records)
    if window_s is None or window_s * 1e9 >= end - start:
        return [(start, end)]
    w = round(window_s * 1e9)
    return [(start + k * w, start + (k + 1) * w) for k in range((end - start) // w)]


def rows_of_bag(job: TrendJob) -> BagOutcome:
    """Analyse ``job.bag`` window by window (see the module docstring).

    Returns
    -------
    BagOutcome
        The rows, or ``error`` (a RotorcmError's message: unreadable bag, no vibration
        topic, too short) with no rows.
    """
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.levels import SeverityConfig
    from fault_analyzer_node.offline import (
        default_segment_s,
        read_bag_records,
        rotor_from_custom_data,
    )
    from fault_analyzer_node.trend_rows import row_from_diagnosis
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.bearing_catalog import bearing_of_record
    from rotorcm.iso20816 import Foundation, MachineGroup

    try:
        with quiet_bag_warnings():
            records = read_bag_records(job.bag)
        rec = records[0]
        bearing = bearing_of_record(job.bearing, rec.custom_data)[0]
        shaft_hz = job.rpm / 60.0 if job.rpm else None
        severity = SeverityConfig(machine_group=MachineGroup(job.machine_group),
                                  foundation=Foundation(job.foundation))
        notes = [n for r in records for n in r.notes]
        rows = []
        source = bag_source(job.bag)
        for t0, t1 in _windows(records, job.window_s):
            blocks = [_slice(r.block, t0, t1) for r in records]
            seg = min(default_segment_s(rec.block.duration_s, rec.shaft, shaft_hz),
                      blocks[0].duration_s)
            cfg = AnalyzerConfig(window_s=seg,
                                 fluid_film=rec.custom_data.get("rotorcm.model") == "gas_journal",
                                 rotor=rotor_from_custom_data(rec.custom_data),
                                 severity=severity)
            shaft = rec.shaft
            if shaft is not None:
                kp = shaft.keyphasor_ns
                shaft = replace(shaft, keyphasor_ns=kp[(kp >= t0) & (kp < t1)].astype(np.int64))
            d = analyze(blocks if len(blocks) > 1 else blocks[0], bearing=bearing, shaft=shaft,
                        shaft_hz=shaft_hz, config=cfg)
            notes += d.notes
            rows.append(row_from_diagnosis(d, machine=job.machine, time_ns=t1, source=source))
    except (RotorcmError, ValueError) as exc:
        return BagOutcome(bag=job.bag, error=f"{type(exc).__name__}: {exc}")
    return BagOutcome(bag=job.bag, rows=rows, notes=list(dict.fromkeys(notes)))


def evaluate_job(job: TrendJob, carry: object) -> tuple[BagOutcome, None]:
    """Study-engine ``evaluate``: one bag per point."""
    return rows_of_bag(job), None
