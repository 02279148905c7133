"""Read rosbag2 MCAP bags (directories with metadata.yaml, split bags, bare .mcap files).

Accepted: bags written by :class:`rotorcm.bag.writer.BagWriter`, by rosbag2 (metadata
versions 4–9: v≤8 QoS as one YAML string with integer enums, v9 as a list), by
rosbags, and single ``.mcap`` files. A file whose writer was killed (no footer) is
recovered transparently: every complete chunk is read and :attr:`BagReader.finished`
is False. Messages come out in log-time order across all files of the bag.

Only files inside the bag directory are read: a ``relative_file_paths`` entry that is
absolute, contains ``..`` or is a symbolic link leading out of the directory raises
:class:`rotorcm.errors.BagError` (:func:`rotorcm.bag.members.bag_member`).

Damage that leaves nothing readable raises :class:`rotorcm.errors.BagError` with a
one-line message; partial damage is logged as a warning on logger ``rotorcm.bag``.
"""

from __future__ import annotations

import functools
import heapq
import logging
import mmap
import os
import re
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from types import TracebackType
from typing import Any, NamedTuple

from rotorcm.bag._mcapfile import ChunkRef, McapContents, RawMessage, open_mcap, read_chunk
from rotorcm.bag.members import bag_member
from rotorcm.bag.metadata import METADATA_FILE, BagMetadata, read_metadata_file
from rotorcm.bag.qos import QosProfile, parse_offers
from rotorcm.bag.schemas import Schema, decoder_for
from rotorcm.errors import BagError

__all__ = ["BagMessage", "BagReader", "TopicInfo"]

_log = logging.getLogger("rotorcm.bag")


class TopicInfo(NamedTuple):
    """One topic of a bag."""

    name: str
    msgtype: str
    count: int  # type: ignore[assignment]  # shadows tuple.count, kept for the API
    serialization_format: str
    offered_qos: tuple[QosProfile, ...]
    type_hash: str


class BagMessage(NamedTuple):
    """One recorded message (times in ns)."""

    topic: str
    log_time_ns: int
    raw: bytes
    publish_time_ns: int


def _natural_key(path: Path) -> tuple[Any, ...]:
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name))


class BagReader:
    """Reader of one bag.

    Parameters
    ----------
    path : str or Path
        Bag directory (with or without ``metadata.yaml``) or one ``.mcap`` file.

    Raises
    ------
    BagError
        Missing path; directory with neither ``metadata.yaml`` nor ``.mcap``; empty,
        truncated-beyond-recovery or non-MCAP file; malformed metadata.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.metadata: BagMetadata | None = None
        if not self.path.exists():
            msg = f"bag not found: {self.path}"
            raise BagError(msg)
        if self.path.is_dir():
            files = self._directory_files()
        else:
            files = [self.path]
        self._files: list[McapContents] = []
        self._bufs: list[mmap.mmap] = []
        try:
            for f in files:
                contents, buf = open_mcap(f)
                self._files.append(contents)
                self._bufs.append(buf)
                for problem in contents.problems:
                    _log.warning("%s: %s", f.name, problem)
        except BagError:
            self.close()
            raise
        if not any(c.finished for c in self._files) and not any(c.channels for c in self._files):
            self.close()
            msg = f"{self.path}: truncated before the first complete chunk; nothing to recover"
            raise BagError(msg)
        self._build_topics()

    # ------------------------------------------------------------------ layout
    def _directory_files(self) -> list[Path]:
        meta_path = self.path / METADATA_FILE
        if meta_path.is_file() or meta_path.is_symlink():
            meta_path = bag_member(self.path, METADATA_FILE)
            self.metadata = read_metadata_file(meta_path)
            if self.metadata.storage_identifier not in ("mcap", ""):
                msg = (f"{self.path}: storage {self.metadata.storage_identifier!r} is not "
                       "supported (only mcap)")
                raise BagError(msg)
            files = [bag_member(self.path, rel) for rel in self.metadata.relative_file_paths]
            missing = [f.name for f in files if not f.is_file()]
            if missing:
                msg = f"{self.path}: file(s) listed in metadata.yaml are missing: {missing}"
                raise BagError(msg)
            if files:
                return files
        files = [bag_member(self.path, f.name)
                 for f in sorted(self.path.glob("*.mcap"), key=_natural_key)]
        if not files:
            msg = f"{self.path}: no metadata.yaml and no .mcap file; not a bag"
            raise BagError(msg)
        return files

    def _build_topics(self) -> None:
        self._channel_topic: list[dict[int, str]] = []
        found: dict[str, dict[str, Any]] = {}
        for contents in self._files:
            mapping: dict[int, str] = {}
            for cid, ch in contents.channels.items():
                mapping[cid] = ch.topic
                schema = contents.schemas.get(ch.schema_id)
                entry = found.setdefault(ch.topic, {
                    "msgtype": schema.name if schema else "",
                    "serialization_format": ch.message_encoding,
                    "offered_qos": self._channel_offers(ch.topic, ch.metadata),
                    "type_hash": ch.metadata.get("topic_type_hash", ""),
                    "count": 0,
                    "schema": schema,
                })
                entry["count"] += contents.counts.get(cid, 0)
            self._channel_topic.append(mapping)
        if self.metadata is not None and self.finished:
            for t in self.metadata.topics:
                entry = found.setdefault(t.name, {"count": 0, "schema": None})
                entry.update(msgtype=t.msgtype, serialization_format=t.serialization_format,
                             offered_qos=t.offered_qos, count=t.message_count,
                             type_hash=t.type_hash or entry.get("type_hash", ""))
        self._schemas = {name: e.get("schema") for name, e in found.items()}
        self.topics: dict[str, TopicInfo] = {
            name: TopicInfo(name, e["msgtype"], int(e["count"]), e["serialization_format"],
                            tuple(e["offered_qos"]), e["type_hash"])
            for name, e in found.items()
        }

    @staticmethod
    def _channel_offers(topic: str, meta: dict[str, str]) -> tuple[QosProfile, ...]:
        try:
            return parse_offers(meta.get("offered_qos_profiles", ""))
        except BagError as exc:
            _log.warning("%s: ignoring unreadable QoS offers: %s", topic, exc)
            return ()

    # -------------------------------------------------------------- properties
    @property
    def files(self) -> list[Path]:
        """The ``.mcap`` files of the bag, in order."""
        return [c.path for c in self._files]

    @property
    def finished(self) -> bool:
        """False if any file lacks its summary or a directory bag lacks metadata.yaml."""
        files_ok = all(c.finished for c in self._files)
        if self.path.is_dir():
            return files_ok and self.metadata is not None
        return files_ok

    @property
    def problems(self) -> list[str]:
        """Damage found while opening (also logged as warnings)."""
        return [f"{c.path.name}: {p}" for c in self._files for p in c.problems]

    @property
    def custom_data(self) -> dict[str, str]:
        """``custom_data`` of metadata.yaml, else of the last ``rosbag2`` MCAP record."""
        if self.metadata is not None and self.metadata.custom_data:
            return dict(self.metadata.custom_data)
        for contents in reversed(self._files):
            for record in reversed(contents.metadata):
                if record.name != "rosbag2" or "serialized_metadata" not in record.metadata:
                    continue
                try:
                    import yaml

                    node = yaml.safe_load(record.metadata["serialized_metadata"])
                    return BagMetadata.from_node(node, source="rosbag2 record").custom_data
                except (BagError, yaml.YAMLError):
                    continue
        return {}

    @property
    def message_count(self) -> int:
        """Number of (readable) messages."""
        return sum(t.count for t in self.topics.values())

    def _time_range(self) -> tuple[int, int]:
        starts = [r.start_ns for c in self._files for r in c.chunks]
        starts += [m[0] for c in self._files for m in c.loose]
        ends = [r.end_ns for c in self._files for r in c.chunks]
        ends += [m[0] for c in self._files for m in c.loose]
        if not starts:
            return 0, 0
        return min(starts), max(ends)

    @property
    def start_ns(self) -> int:
        """Log time of the first message (ns); 0 for an empty bag."""
        return self._time_range()[0]

    @property
    def end_ns(self) -> int:
        """Log time of the last message (ns); 0 for an empty bag."""
        return self._time_range()[1]

    @property
    def duration_ns(self) -> int:
        """``end_ns - start_ns`` (ns)."""
        start, end = self._time_range()
        return end - start

    @property
    def size_bytes(self) -> int:
        """Total size of the bag's files (bytes)."""
        return sum(c.size for c in self._files)

    def schema(self, topic: str) -> Schema:
        """Schema stored for ``topic`` (encoding ``""`` and no text if the bag has none)."""
        info = self.topics[topic]
        record = self._schemas.get(topic)
        if record is None:
            return Schema(info.msgtype, "", "", info.type_hash)
        return Schema(info.msgtype, record.encoding, record.data.decode("utf-8", "replace"),
                      info.type_hash)

    # ---------------------------------------------------------------- messages
    def messages(
        self, topics: Iterable[str] | None = None, start_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Messages in log-time order (ties: file order).

        Parameters
        ----------
        topics : iterable of str, optional
            Only these topics (default all).
        start_ns : int, optional
            Only messages with ``log_time_ns >= start_ns``.

        Yields
        ------
        BagMessage
            ``(topic, log_time_ns, raw, publish_time_ns)``.
        """
        wanted = None if topics is None else set(topics)
        t0 = -1 if start_ns is None else int(start_ns)
        sources: list[tuple[int, int, int, Callable[[], list[RawMessage]]]] = []
        for fi, contents in enumerate(self._files):
            buf = self._bufs[fi]
            ids = {cid for cid, name in self._channel_topic[fi].items()
                   if wanted is None or name in wanted}
            if not ids:
                continue
            for ci, ref in enumerate(contents.chunks):
                if ref.end_ns >= t0:
                    sources.append((ref.start_ns, fi, ci, self._loader(buf, ref, contents)))
            if contents.loose:
                first = min(m[0] for m in contents.loose)
                sources.append((first, fi, len(contents.chunks),
                                functools.partial(list, contents.loose)))
        sources.sort(key=lambda s: s[:3])
        heap: list[tuple[int, int, int, int, str, RawMessage]] = []
        i = 0
        while i < len(sources) or heap:
            while i < len(sources) and (not heap or sources[i][0] <= heap[0][0]):
                _start, fi, ci, load = sources[i]
                i += 1
                names = self._channel_topic[fi]
                for k, m in enumerate(load()):
                    name = names.get(m[2])
                    if name is None or m[0] < t0 or (wanted is not None and name not in wanted):
                        continue
                    heapq.heappush(heap, (m[0], fi, ci, k, name, m))
            if heap:
                _t, _fi, _ci, _k, name, m = heapq.heappop(heap)
                yield BagMessage(name, m[0], m[3], m[1])

    def decoded(
        self, topics: Iterable[str] | None = None, start_ns: int | None = None,
    ) -> Iterator[tuple[str, int, Any]]:
        """Like :meth:`messages` but deserialized: ``(topic, log_time_ns, message)``.

        Types come from the typestore or, failing that, from the bag's own schema
        text; where the bag's text defines a type differently (recorded before a message
        gained fields), from that text (:func:`~rotorcm.bag.schemas.decoder_for`, said in
        one info line): such messages have the fields they were recorded with. A topic
        whose type cannot be resolved, or whose payload does not decode, is skipped with
        one warning (the rest of the bag is still read).
        """
        names = set(self.topics) if topics is None else set(topics)
        decoders: dict[str, Callable[[bytes], Any]] = {}
        for name in sorted(names):
            info = self.topics.get(name)
            if info is None:
                continue
            decode, note = (decoder_for(self.schema(name)) if info.serialization_format == "cdr"
                            else (None, f"unknown message type {info.msgtype!r}"))
            if decode is None:
                _log.warning("%s: %s; skipping this topic", name, note)
                continue
            if note:
                _log.info("%s: %s", name, note)
            decoders[name] = decode
        broken: set[str] = set()
        for m in self.messages(set(decoders), start_ns=start_ns):
            if m.topic in broken:
                continue
            try:
                msg = decoders[m.topic](m.raw)
            except Exception as exc:  # rosbags raises several types
                _log.warning("%s: payload does not decode as %s (%s); skipping this topic",
                             m.topic, self.topics[m.topic].msgtype, exc)
                broken.add(m.topic)
                continue
            yield m.topic, m.log_time_ns, msg

    @staticmethod
    def _loader(buf: mmap.mmap, ref: ChunkRef,
                contents: McapContents) -> Callable[[], list[RawMessage]]:
        def load() -> list[RawMessage]:
            try:
                return read_chunk(buf, ref)
            except ValueError as exc:
                _log.warning("%s: skipping damaged chunk at byte %d: %s",
                             contents.path.name, ref.offset, exc)
                return []
        return load

    # ------------------------------------------------------------------- close
    def close(self) -> None:
        """Release the mapped files."""
        for buf in self._bufs:
            try:
                buf.close()
            except (BufferError, ValueError):
                pass
        self._bufs = []

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
