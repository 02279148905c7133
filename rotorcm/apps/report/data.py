"""Read one bag into the arrays a report needs (no plotting, no ROS graph).

Each ``VibrationChunk`` topic is read with the analyzer's
:func:`fault_analyzer_node.offline.read_bag_record` (the longest contiguous run of blocks,
the shaft reference over it, and notes on what was skipped), so a report and
``rotorcm analyze`` see the same record. The report keeps one record per quantity
(displacement, velocity, acceleration, force: the topic with most messages) because the
phase portraits pair displacement with velocity. Everything dropped is written into
:attr:`BagData.notes`, so the report says what was lost instead of hiding it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from rotorcm.bag.reader import BagReader
from rotorcm.errors import BagError, SignalError
from rotorcm.messages import VIBRATION_TYPE
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

__all__ = ["IMPORT_KEY", "MAIN_ORDER", "SIM_PARAMS_KEY", "BagData", "Record", "bearing_overrides",
           "load_bag"]

#: custom_data keys written by ``rotorcm simulate`` and ``rotorcm import``
SIM_PARAMS_KEY = "rotorcm.sim_params"
IMPORT_KEY = "rotorcm.import"
#: quantity of the record a report is built on, first present wins
MAIN_ORDER = (Quantity.DISPLACEMENT, Quantity.ACCELERATION, Quantity.VELOCITY, Quantity.FORCE)


@dataclass(frozen=True, slots=True)
class Record:
    """One contiguous multi-channel record of one quantity.

    Attributes
    ----------
    topic : str
        Topic it was read from.
    block : VibrationBlock
        All samples (channels × n); ``stamp_ns`` is the first sample's time.
    shaft : ShaftReference or None
        Shaft reference over the record (keyphasor instants inside it, mean speed).
    """

    topic: str
    block: VibrationBlock = field(repr=False)
    shaft: ShaftReference | None = field(repr=False, default=None)


@dataclass(frozen=True, slots=True)
class BagData:
    """What a report reads from a bag.

    Attributes
    ----------
    path : Path
        The bag.
    records : dict
        ``Quantity`` → :class:`Record`.
    shaft : ShaftReference or None
        Shaft reference over the main record (first quantity of :data:`MAIN_ORDER`).
    custom_data : dict
        The bag's custom_data (strings).
    sim_params : dict or None
        Parsed ``rotorcm.sim_params`` JSON.
    import_meta : dict or None
        Parsed ``rotorcm.import`` JSON.
    topics : dict
        Topic → (type, count) of the whole bag.
    notes : list of str
        Problems met while reading (gaps, undecodable messages, bad JSON, NaN samples).
    """

    path: Path
    records: dict[Quantity, Record]
    shaft: ShaftReference | None
    custom_data: dict[str, str]
    sim_params: dict[str, object] | None
    import_meta: dict[str, object] | None
    topics: dict[str, tuple[str, int]]
    notes: list[str]

    @property
    def main(self) -> Record:
        """The record the report is built on."""
        return next(self.records[q] for q in MAIN_ORDER if q in self.records)


def _json(custom: dict[str, str], key: str, notes: list[str]) -> dict[str, object] | None:
    text = custom.get(key)
    if text is None:
        return None
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        notes.append(f"custom_data {key} is not valid JSON ({exc.msg}); ignored")
        return None
    if not isinstance(value, dict):
        notes.append(f"custom_data {key} is not a JSON object; ignored")
        return None
    return value


def load_bag(path: str | os.PathLike[str]) -> BagData:
    """Read the vibration records, shaft reference and metadata of a bag.

    Parameters
    ----------
    path : str or Path
        Bag directory or ``.mcap`` file.

    Returns
    -------
    BagData

    Raises
    ------
    BagError
        Missing or unreadable bag (from :class:`~rotorcm.bag.reader.BagReader`), or a bag
        with no decodable ``VibrationChunk`` message.
    """
    from fault_analyzer_node.offline import read_bag_record

    p = Path(path)
    notes: list[str] = []
    with BagReader(p) as reader:
        topics = {name: (t.msgtype, t.count) for name, t in reader.topics.items()}
        custom = dict(reader.custom_data)
        notes += [f"bag damage: {pr}" for pr in reader.problems]
        if not reader.finished:
            notes.append("the bag was not closed cleanly (writer killed); complete chunks "
                         "were recovered")
    vib_topics = sorted((n for n, (t, _) in topics.items() if t == VIBRATION_TYPE),
                        key=lambda n: (-topics[n][1], n))
    records: dict[Quantity, Record] = {}
    for name in vib_topics:
        try:
            rec = read_bag_record(p, topic=name)
        except SignalError as exc:
            notes.append(f"{name}: {exc}")
            continue
        notes += [f"{name}: {n}" for n in rec.notes]
        q = rec.block.quantity
        if q in records:
            notes.append(f"{name}: a second {q.name.lower()} topic; only "
                         f"{records[q].topic} is reported")
            continue
        bad_n = int(np.count_nonzero(~np.isfinite(rec.block.samples)))
        if bad_n:
            notes.append(f"{name}: {bad_n} NaN/inf sample(s); figures and analyses that "
                         "need finite samples say so")
        records[q] = Record(topic=name, block=rec.block, shaft=rec.shaft)
    if not records:
        msg = (f"{p}: no decodable {VIBRATION_TYPE} message "
               f"(topics: {', '.join(sorted(topics)) or 'none'})")
        raise BagError(msg)
    main = next(records[q] for q in MAIN_ORDER if q in records)
    return BagData(path=p, records=records, shaft=main.shaft, custom_data=custom,
                   sim_params=_json(custom, SIM_PARAMS_KEY, notes),
                   import_meta=_json(custom, IMPORT_KEY, notes), topics=topics, notes=notes)


def bearing_overrides(sim_params: dict[str, object]) -> dict[str, object]:
    """Bearing-geometry keys of a flat ``rotorcm.sim_params`` dict (for ``load_preset``)."""
    from rotorcm.bearings import BearingGeometry

    names = {f.name for f in fields(BearingGeometry)} - {"name", "description"}
    return {k: v for k, v in sim_params.items() if k in names}
