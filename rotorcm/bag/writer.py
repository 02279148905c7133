"""Write rosbag2 (Jazzy) MCAP bags: raw CDR bytes in, byte-exact layout out.

The bag is a directory ``<name>/`` holding ``<name>_0.mcap`` and, once closed,
``metadata.yaml`` (version 9). Inside the MCAP: header profile ``ros2``; one
``ros2msg`` schema per type (root text + dependency blocks); one ``cdr`` channel per
topic with metadata ``offered_qos_profiles`` (v9 YAML, string enums) and
``topic_type_hash``; a ``rosbag2`` metadata record with ``serialized_metadata`` at the
start and again, complete, at the end; chunks (optionally zstd/lz4 compressed) with
message indexes, then the summary (schemas, channels, statistics, chunk and metadata
indexes). This is what ``ros2 bag record -s mcap`` writes [1]_ [2]_.

Crash safety: records go straight to the file descriptor (no user-space buffer), so
a writer killed with SIGKILL loses at most the chunk being filled; the complete
chunks before it are recovered by :class:`rotorcm.bag.reader.BagReader` and by
:func:`rotorcm.bag.repair.repair_bag`.

References
----------
.. [1] ros2/rosbag2 ``rosbag2_storage_mcap/src/mcap_storage.cpp`` (jazzy).
.. [2] ros2/rosbag2 ``rosbag2_cpp/src/rosbag2_cpp/writers/sequential_writer.cpp`` and
   ``rosbag2_storage/include/rosbag2_storage/yaml.hpp`` (jazzy): bag directory and
   ``metadata.yaml`` layout.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Mapping, Sequence
from dataclasses import replace
from enum import StrEnum
from pathlib import Path
from types import TracebackType
from typing import IO, cast

from mcap.writer import CompressionType, Writer

from rotorcm import __version__
from rotorcm.bag.metadata import (
    METADATA_FILE,
    TIME_MAX_NS,
    BagMetadata,
    FileEntry,
    TopicEntry,
)
from rotorcm.bag.qos import QosProfile, dump_offers
from rotorcm.bag.schemas import Schema, schema_for
from rotorcm.errors import BagError

__all__ = ["DEFAULT_CHUNK_SIZE", "BagWriter", "Compression"]

#: libmcap's default chunk size (bytes), which rosbag2 uses
DEFAULT_CHUNK_SIZE = 768 * 1024


class Compression(StrEnum):
    """MCAP chunk compression (rosbag2 presets ``zstd_fast``/``zstd_small`` use zstd)."""

    NONE = "none"
    ZSTD = "zstd"
    LZ4 = "lz4"


_MCAP_COMPRESSION = {
    Compression.NONE: CompressionType.NONE,
    Compression.ZSTD: CompressionType.ZSTD,
    Compression.LZ4: CompressionType.LZ4,
}


class _DirectStream:
    """Unbuffered write-only file: every ``write`` reaches the kernel before returning."""

    def __init__(self, path: Path) -> None:
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
            self._pos += n
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered."""

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class _Topic:
    __slots__ = ("channel_id", "count", "entry")

    def __init__(self, channel_id: int, entry: TopicEntry) -> None:
        self.channel_id = channel_id
        self.entry = entry
        self.count = 0


def _check_custom(custom_data: Mapping[str, str] | None) -> dict[str, str]:
    data = dict(custom_data or {})
    for key, value in data.items():
        if not isinstance(key, str) or not isinstance(value, str):
            msg = f"custom_data must map str to str, got {key!r}: {type(value).__name__}"
            raise BagError(msg)
    return data


class BagWriter:
    """Writer of one rosbag2-compatible MCAP bag directory.

    Parameters
    ----------
    path : str or Path
        Bag directory to create; must not exist (as ``ros2 bag record -o``).
    compression : Compression or str
        Chunk compression: ``"none"`` (rosbag2's default), ``"zstd"`` or ``"lz4"``.
    custom_data : mapping of str to str, optional
        Stored in ``metadata.yaml`` ``custom_data`` and in the ``rosbag2`` record
        (e.g. ``{"rotorcm.sim_params": json_text}``).
    chunk_size : int
        Target uncompressed chunk size (bytes); a SIGKILL loses at most one chunk.

    Raises
    ------
    BagError
        If ``path`` exists, a parameter is invalid, or the file cannot be created.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from rotorcm.typestore import serialize, typestore
    >>> msg = typestore().types["std_msgs/msg/String"](data="hi")
    >>> raw_cdr = serialize(msg, "std_msgs/msg/String")
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> with BagWriter(tmp / "bag") as w:
    ...     w.add_topic("/chatter", "std_msgs/msg/String")
    ...     w.write("/chatter", 1_000_000_000, raw_cdr)
    1
    >>> sorted(p.name for p in (tmp / "bag").iterdir())
    ['bag_0.mcap', 'metadata.yaml']
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        compression: Compression | str = Compression.NONE,
        custom_data: Mapping[str, str] | None = None,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
    ) -> None:
        self.path = Path(path)
        try:
            self.compression = Compression(compression)
        except ValueError:
            choices = ", ".join(c.value for c in Compression)
            msg = f"invalid compression {compression!r}: allowed {choices}"
            raise BagError(msg) from None
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1024:
            msg = f"invalid chunk_size {chunk_size!r}: allowed integer >= 1024 (bytes)"
            raise BagError(msg)
        self.custom_data = _check_custom(custom_data)
        if self.path.exists():
            msg = f"output bag {self.path} already exists"
            raise BagError(msg)
        try:
            self.path.mkdir(parents=True)
            self.file_name = f"{self.path.name}_0.mcap"
            self._stream = _DirectStream(self.path / self.file_name)
        except OSError as exc:
            msg = f"cannot create bag {self.path}: {exc.strerror}"
            raise BagError(msg) from None
        self._mcap = Writer(cast("IO[bytes]", self._stream), chunk_size=chunk_size,
                            compression=_MCAP_COMPRESSION[self.compression])
        self._mcap.start(profile="ros2", library=f"rotorcm-{__version__}")
        self._lock = threading.Lock()
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._start_ns: int | None = None
        self._end_ns = 0
        self._count = 0
        self._closed = False
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": self._metadata().serialized()})

    # ------------------------------------------------------------------ topics
    def add_topic(
        self,
        topic: str,
        msgtype: str,
        offered_qos: Sequence[QosProfile] | None = None,
        *,
        type_hash: str | None = None,
        schema: Schema | None = None,
    ) -> int:
        """Register ``topic`` of ``msgtype`` (``pkg/msg/Type``); returns its channel id.

        Parameters
        ----------
        topic : str
            Topic name as recorded (e.g. ``/rotor/vibration/displacement``).
        msgtype : str
            Full type name.
        offered_qos : sequence of QosProfile, optional
            The publishers' offers (empty: the player will offer reliable).
        type_hash : str, optional
            RIHS01 hash; default from the installed interface / typestore.
        schema : Schema, optional
            Schema to store verbatim (e.g. copied from another bag); default looked up
            with :func:`rotorcm.bag.schemas.schema_for`.

        Raises
        ------
        BagError
            If the topic is already registered with another type, or the bag is closed.
        """
        with self._lock:
            self._check_open()
            known = self._topics.get(topic)
            if known is not None:
                if known.entry.msgtype != msgtype:
                    msg = (f"topic {topic} already registered as {known.entry.msgtype}, "
                           f"not {msgtype}")
                    raise BagError(msg)
                return known.channel_id
            if schema is None:
                schema = schema_for(msgtype)
            schema_id = self._schemas.get(msgtype)
            if schema_id is None:
                schema_id = self._mcap.register_schema(
                    name=msgtype, encoding=schema.encoding, data=schema.data.encode("utf-8"))
                self._schemas[msgtype] = schema_id
            digest = type_hash if type_hash is not None else schema.type_hash
            offers = tuple(offered_qos or ())
            channel_id = self._mcap.register_channel(
                topic=topic, message_encoding="cdr", schema_id=schema_id,
                metadata={"offered_qos_profiles": dump_offers(offers),
                          "topic_type_hash": digest})
            entry = TopicEntry(name=topic, msgtype=msgtype, offered_qos=offers, type_hash=digest)
            self._topics[topic] = _Topic(channel_id, entry)
            return channel_id

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics: name → type."""
        return {name: t.entry.msgtype for name, t in self._topics.items()}

    # ---------------------------------------------------------------- messages
    def write(
        self, topic: str, log_time_ns: int, raw: bytes | bytearray | memoryview,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append the serialized message ``raw`` (written unchanged) on ``topic``.

        Parameters
        ----------
        topic : str
            A topic registered with :meth:`add_topic`.
        log_time_ns : int
            Receive time (ns since the epoch of the recording clock).
        raw : bytes-like
            CDR payload.
        publish_time_ns : int, optional
            Source (publication) time (ns); default ``log_time_ns``.

        Raises
        ------
        BagError
            Unknown topic, negative time, or closed bag.
        """
        t = int(log_time_ns)
        p = t if publish_time_ns is None else int(publish_time_ns)
        with self._lock:
            self._check_open()
            entry = self._topics.get(topic)
            if entry is None:
                msg = f"topic {topic} is not registered in bag {self.path} (call add_topic first)"
                raise BagError(msg)
            if t < 0 or p < 0:
                msg = f"{topic}: time stamps must be >= 0 ns, got log {t}, publish {p}"
                raise BagError(msg)
            self._mcap.add_message(channel_id=entry.channel_id, log_time=t,
                                   data=bytes(raw) if not isinstance(raw, bytes) else raw,
                                   publish_time=p, sequence=0)
            entry.count += 1
            self._count += 1
            if self._start_ns is None or t < self._start_ns:
                self._start_ns = t
            self._end_ns = max(self._end_ns, t)

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._count

    def set_custom_data(self, key: str, value: str) -> None:
        """Add or replace one ``custom_data`` entry (stored at close)."""
        self.custom_data.update(_check_custom({key: value}))

    def flush(self) -> None:
        """Close the chunk being filled so everything written so far survives a crash."""
        with self._lock:
            self._check_open()
            self._mcap.flush()

    # ------------------------------------------------------------------- close
    def _metadata(self) -> BagMetadata:
        start = TIME_MAX_NS if self._start_ns is None else self._start_ns
        duration = 0 if self._start_ns is None else self._end_ns - self._start_ns
        topics = [replace(t.entry, message_count=t.count) for t in self._topics.values()]
        return BagMetadata(
            duration_ns=duration, starting_time_ns=start, message_count=self._count,
            topics=topics, relative_file_paths=[self.file_name],
            files=[FileEntry(self.file_name, start, duration, self._count)],
            custom_data=dict(self.custom_data))

    def _check_open(self) -> None:
        if self._closed:
            msg = f"bag {self.path} is already closed"
            raise BagError(msg)

    def close(self) -> BagMetadata:
        """Finish the MCAP (summary, indexes) and write ``metadata.yaml``; idempotent."""
        with self._lock:
            meta = self._metadata()
            if self._closed:
                return meta
            self._closed = True
            try:
                self._mcap.flush()  # last chunk first, then the final record, as rosbag2
                self._mcap.add_metadata("rosbag2", {"serialized_metadata": meta.serialized()})
                self._mcap.finish()
            finally:
                self._stream.close()
            (self.path / METADATA_FILE).write_text(meta.file_text(), "utf-8")
            return meta

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._closed

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
