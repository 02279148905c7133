"""Turn an unfinished bag (writer killed) into a finished one with every complete chunk.

The recovered messages are rewritten, payloads unchanged, into a new MCAP with a
summary and a ``metadata.yaml``; topics keep their type, schema text, type hash and
QoS offers, and the bag keeps its ``custom_data``. In place (the default) the damaged
files are kept beside the new one with the suffix ``.unfinished`` (no data is
deleted); with ``output`` the repaired bag goes to a new directory. Only files inside the
bag directory are read, renamed or written (:func:`rotorcm.bag.members.bag_member`): a bag
naming files elsewhere is refused before anything is touched.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from rotorcm.bag.members import bag_member
from rotorcm.bag.reader import BagReader
from rotorcm.bag.writer import BagWriter, Compression
from rotorcm.errors import BagError

__all__ = ["STAGING_DIR", "RepairReport", "repair_bag"]

#: folder inside the bag directory where the repaired file is written before it is moved
STAGING_DIR = ".rotorcm-repair-tmp"


@dataclass
class RepairReport:
    """Outcome of :func:`repair_bag`."""

    path: Path                      #: the repaired bag directory
    was_finished: bool              #: True if nothing needed repair
    message_count: int = 0          #: messages in the repaired bag
    topic_counts: dict[str, int] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)  #: damage found in the input
    kept_files: list[Path] = field(default_factory=list)  #: damaged originals kept


def _copy(reader: BagReader, out: Path, compression: Compression) -> BagWriter:
    writer = BagWriter(out, compression=compression, custom_data=reader.custom_data)
    try:
        for name, info in reader.topics.items():
            writer.add_topic(name, info.msgtype, info.offered_qos, type_hash=info.type_hash,
                             schema=reader.schema(name))
        for m in reader.messages():
            writer.write(m.topic, m.log_time_ns, m.raw, m.publish_time_ns)
    finally:
        writer.close()
    return writer


def repair_bag(
    path: str | os.PathLike[str], *, output: str | os.PathLike[str] | None = None,
    compression: Compression | str = Compression.NONE, force: bool = False,
) -> RepairReport:
    """Rewrite the bag at ``path`` as a finished bag.

    Parameters
    ----------
    path : str or Path
        Bag directory or ``.mcap`` file.
    output : str or Path, optional
        New bag directory; default: repair in place.
    compression : Compression or str
        Chunk compression of the rewritten file.
    force : bool
        Rewrite even a bag that is already finished.

    Returns
    -------
    RepairReport

    Raises
    ------
    BagError
        If nothing can be read, or ``output`` exists.
    """
    src = Path(path)
    if output is None and not src.is_dir():
        output = src.with_name(src.stem + "_repaired")  # a bare .mcap: new bag beside it
    with BagReader(src) as reader:
        problems = reader.problems
        counts = {n: t.count for n, t in reader.topics.items()}
        if reader.finished and not force and output is None:
            return RepairReport(src, True, reader.message_count, counts, problems)
        if output is not None:
            dest = Path(output)
            if dest.exists():
                msg = f"output bag {dest} already exists"
                raise BagError(msg)
            writer = _copy(reader, dest, Compression(compression))
            return RepairReport(dest, False, writer.message_count, _counts(dest), problems)
        # staged inside the bag directory (never beside it): a leftover of an interrupted
        # repair is ours to remove
        tmp = bag_member(src, STAGING_DIR)
        if tmp.is_symlink():
            tmp.unlink()
        elif tmp.exists():
            shutil.rmtree(tmp)
        staged = tmp / src.name
        writer = _copy(reader, staged, Compression(compression))
        # every file renamed below must be a member of the bag (the reader checked the
        # names it read; checked again here, right where files are moved)
        originals = [bag_member(src, str(f.relative_to(src))) for f in reader.files]
    # the reader is closed (files unmapped) before anything is moved
    kept = []
    for f in [*originals, bag_member(src, "metadata.yaml")]:
        if f.exists():
            target = f.with_name(f.name + ".unfinished")
            os.replace(f, target)
            kept.append(target)
    for f in staged.iterdir():
        os.replace(f, src / f.name)
    shutil.rmtree(tmp)
    return RepairReport(src, False, writer.message_count, _counts(src), problems, kept)


def _counts(bag: Path) -> dict[str, int]:
    with BagReader(bag) as reader:
        if not reader.finished:
            msg = f"repaired bag {bag} did not read back as finished"
            raise BagError(msg)
        return {n: t.count for n, t in reader.topics.items()}
