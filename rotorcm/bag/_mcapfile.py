"""Low-level access to one MCAP file: summary or recovery scan, chunk decoding.

A finished file is read through its summary (footer → schemas, channels,
statistics, chunk and metadata indexes). A file without a valid footer (writer
killed, file cut) is scanned record by record from the start; every complete chunk
whose CRC (when set) and decompression check out is kept, and the scan stops at the
first incomplete or corrupt record. Both paths give the same :class:`McapContents`,
so readers, players and repair do not care which one was taken.

References
----------
.. [1] MCAP specification, https://mcap.dev/spec (records, opcodes, footer layout).
"""

from __future__ import annotations

import logging
import mmap
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Metadata, Schema

from rotorcm.errors import BagError

__all__ = ["MAGIC", "ChunkRef", "McapContents", "RawMessage", "open_mcap", "read_chunk"]

_log = logging.getLogger("rotorcm.bag")

MAGIC = b"\x89MCAP0\r\n"
_HEAD = struct.Struct("<BQ")
_FOOTER_LEN = 1 + 8 + 20
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 1, 2, 3, 4, 5, 6
_OP_CHUNK_INDEX, _OP_STATISTICS, _OP_METADATA, _OP_METADATA_INDEX = 8, 11, 12, 13
_OP_DATA_END = 15
_MSG_HEAD = struct.Struct("<HIQQ")

#: (log_time_ns, publish_time_ns, channel_id, payload)
RawMessage = tuple[int, int, int, bytes]


@dataclass
class ChunkRef:
    """Where a chunk record lives (record start offset, total length) and its time range."""

    offset: int
    length: int
    start_ns: int
    end_ns: int


@dataclass
class McapContents:
    """What one MCAP file holds (no message payloads)."""

    path: Path
    profile: str = ""
    finished: bool = False
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunks: list[ChunkRef] = field(default_factory=list)
    loose: list[RawMessage] = field(default_factory=list)
    counts: dict[int, int] = field(default_factory=dict)
    metadata: list[Metadata] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    size: int = 0

    @property
    def message_count(self) -> int:
        """Messages in this file (complete chunks only when unfinished)."""
        return sum(self.counts.values())


def _prefixed(buf: memoryview | bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    pos += 4
    return bytes(buf[pos:pos + n]).decode("utf-8"), pos + n


def _string_map(buf: memoryview | bytes, pos: int) -> tuple[dict[str, str], int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    pos += 4
    end = pos + n
    out: dict[str, str] = {}
    while pos < end:
        key, pos = _prefixed(buf, pos)
        value, pos = _prefixed(buf, pos)
        out[key] = value
    return out, end


def _schema(body: memoryview) -> Schema:
    (sid,) = struct.unpack_from("<H", body, 0)
    name, pos = _prefixed(body, 2)
    encoding, pos = _prefixed(body, pos)
    (n,) = struct.unpack_from("<I", body, pos)
    return Schema(id=sid, name=name, encoding=encoding, data=bytes(body[pos + 4:pos + 4 + n]))


def _channel(body: memoryview) -> Channel:
    cid, sid = struct.unpack_from("<HH", body, 0)
    topic, pos = _prefixed(body, 4)
    encoding, pos = _prefixed(body, pos)
    meta, _ = _string_map(body, pos)
    return Channel(id=cid, schema_id=sid, topic=topic, message_encoding=encoding, metadata=meta)


def _metadata(body: memoryview) -> Metadata:
    name, pos = _prefixed(body, 0)
    meta, _ = _string_map(body, pos)
    return Metadata(name=name, metadata=meta)


def _message(body: memoryview) -> RawMessage:
    cid, _seq, log_time, publish_time = _MSG_HEAD.unpack_from(body, 0)
    return log_time, publish_time, cid, bytes(body[_MSG_HEAD.size:])


def _decompress(body: memoryview) -> bytes:
    """Uncompressed records of a chunk record body; raises ValueError if corrupt."""
    _start, _end, size, crc = struct.unpack_from("<QQQI", body, 0)
    compression, pos = _prefixed(body, 28)
    (n,) = struct.unpack_from("<Q", body, pos)
    data = body[pos + 8:pos + 8 + n]
    if len(data) != n:
        msg = "chunk data shorter than its length field"
        raise ValueError(msg)
    try:
        if compression == "":
            out = bytes(data)
        elif compression == "zstd":
            import zstandard

            out = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        elif compression == "lz4":
            import lz4.frame

            out = lz4.frame.decompress(bytes(data))
        else:
            msg = f"unsupported chunk compression {compression!r}"
            raise ValueError(msg)
    except ValueError:
        raise
    except Exception as exc:  # zstandard.ZstdError, lz4's RuntimeError, MemoryError
        msg = f"{compression} decompression failed: {exc}"
        raise ValueError(msg) from None
    if len(out) != size:
        msg = f"chunk decompressed to {len(out)} bytes, header says {size}"
        raise ValueError(msg)
    if crc and zlib.crc32(out) != crc:
        msg = "chunk CRC mismatch"
        raise ValueError(msg)
    return out


def _chunk_records(data: bytes, contents: McapContents | None) -> list[RawMessage]:
    """Messages of decompressed chunk ``data``; schemas/channels go into ``contents``."""
    view = memoryview(data)
    pos, size = 0, len(data)
    out: list[RawMessage] = []
    while pos + 9 <= size:
        op, length = _HEAD.unpack_from(view, pos)
        body = view[pos + 9:pos + 9 + length]
        if len(body) != length:
            msg = "record inside chunk overruns the chunk"
            raise ValueError(msg)
        if op == _OP_MESSAGE:
            out.append(_message(body))
        elif contents is not None and op == _OP_SCHEMA:
            s = _schema(body)
            contents.schemas.setdefault(s.id, s)
        elif contents is not None and op == _OP_CHANNEL:
            c = _channel(body)
            contents.channels.setdefault(c.id, c)
        pos += 9 + length
    return out


def read_chunk(buf: mmap.mmap | bytes, ref: ChunkRef) -> list[RawMessage]:
    """Messages of the chunk at ``ref`` in file order; raises ValueError if corrupt.

    Raises
    ------
    ValueError
        The chunk index points past the end of the file or at another record, or the chunk is
        malformed.
    """
    if ref.offset + ref.length > len(buf):
        msg = "chunk index points past the end of the file"
        raise ValueError(msg)
    try:
        op, _length = _HEAD.unpack_from(buf, ref.offset)
        if op != _OP_CHUNK:
            msg = f"chunk index points at a record with opcode {op}"
            raise ValueError(msg)
        view = memoryview(buf)[ref.offset + 9:ref.offset + ref.length]
        return _chunk_records(_decompress(view), None)
    except (struct.error, UnicodeDecodeError) as exc:
        msg = f"malformed chunk: {exc}"
        raise ValueError(msg) from None


def _read_summary(buf: mmap.mmap, contents: McapContents) -> bool:
    size = len(buf)
    if size < 8 + _FOOTER_LEN + 8 or buf[size - 8:] != MAGIC:
        return False
    foot = size - 8 - _FOOTER_LEN
    op, length = _HEAD.unpack_from(buf, foot)
    if op != _OP_FOOTER or length != 20:
        return False
    summary_start, _offsets, _crc = struct.unpack_from("<QQI", buf, foot + 9)
    if summary_start == 0 or summary_start > foot:
        return False
    view = memoryview(buf)
    pos, meta_offsets, stats_counts = summary_start, [], None
    while pos + 9 <= foot:
        op, length = _HEAD.unpack_from(buf, pos)
        body = view[pos + 9:pos + 9 + length]
        if pos + 9 + length > foot:
            return False
        if op == _OP_SCHEMA:
            s = _schema(body)
            contents.schemas[s.id] = s
        elif op == _OP_CHANNEL:
            c = _channel(body)
            contents.channels[c.id] = c
        elif op == _OP_CHUNK_INDEX:
            start, end, offset, clen = struct.unpack_from("<QQQQ", body, 0)
            contents.chunks.append(ChunkRef(offset, clen, start, end))
        elif op == _OP_STATISTICS:
            (n,) = struct.unpack_from("<Q", body, 0)
            (nbytes,) = struct.unpack_from("<I", body, 42)
            stats_counts = {}
            for i in range(nbytes // 10):
                cid, cnt = struct.unpack_from("<HQ", body, 46 + 10 * i)
                stats_counts[cid] = cnt
            if n and not stats_counts:
                return False
        elif op == _OP_METADATA_INDEX:
            offset, _mlen = struct.unpack_from("<QQ", body, 0)
            meta_offsets.append(offset)
        pos += 9 + length
    if stats_counts is None or (sum(stats_counts.values()) and not contents.chunks):
        return False  # no statistics, or unchunked messages: take the scan path
    for offset in meta_offsets:
        op, length = _HEAD.unpack_from(buf, offset)
        if op == _OP_METADATA:
            contents.metadata.append(_metadata(view[offset + 9:offset + 9 + length]))
    contents.counts = {cid: n for cid, n in stats_counts.items() if n}
    contents.finished = True
    return True


def _scan(buf: mmap.mmap, contents: McapContents) -> None:
    """Walk the data section, keeping every complete chunk; stop at damage."""
    size = len(buf)
    view = memoryview(buf)
    pos = 8
    while True:
        if pos + 9 > size:
            if pos < size:
                contents.problems.append(f"file ends inside a record header at byte {pos}")
            break
        op, length = _HEAD.unpack_from(buf, pos)
        end = pos + 9 + length
        if op == 0 or end > size:
            kind = "corrupt record" if op == 0 else "incomplete record"
            contents.problems.append(f"{kind} at byte {pos} (opcode {op}); stopped there")
            break
        body = view[pos + 9:end]
        try:
            if op == _OP_CHUNK:
                start, stop = struct.unpack_from("<QQ", body, 0)
                msgs = _chunk_records(_decompress(body), contents)
                if msgs:
                    contents.chunks.append(ChunkRef(pos, end - pos, start, stop))
                    for _t, _p, cid, _d in msgs:
                        contents.counts[cid] = contents.counts.get(cid, 0) + 1
            elif op == _OP_SCHEMA:
                s = _schema(body)
                contents.schemas.setdefault(s.id, s)
            elif op == _OP_CHANNEL:
                c = _channel(body)
                contents.channels.setdefault(c.id, c)
            elif op == _OP_MESSAGE:
                m = _message(body)
                contents.loose.append(m)
                contents.counts[m[2]] = contents.counts.get(m[2], 0) + 1
            elif op == _OP_METADATA:
                contents.metadata.append(_metadata(body))
            elif op in (_OP_DATA_END, _OP_FOOTER):
                contents.finished = True  # data section complete; summary unusable
                break
        except (ValueError, struct.error, UnicodeDecodeError) as exc:
            contents.problems.append(f"damaged record at byte {pos} (opcode {op}): {exc}; "
                                     "skipped")
        pos = end
    if not contents.finished:
        contents.problems.insert(0, "no summary/footer (writer did not finish)")


def open_mcap(path: Path) -> tuple[McapContents, mmap.mmap]:
    """Open ``path`` and index it; returns the contents and the mapped file.

    Raises
    ------
    BagError
        Empty file, not an MCAP file (bad magic), or no header.
    """
    try:
        size = path.stat().st_size
    except OSError as exc:
        msg = f"cannot open {path}: {exc.strerror}"
        raise BagError(msg) from None
    if size == 0:
        msg = f"{path} is empty (0 bytes)"
        raise BagError(msg)
    with path.open("rb") as f:
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    if size < 8 or buf[:8] != MAGIC:
        buf.close()
        msg = f"{path} is not an MCAP file (bad magic bytes)"
        raise BagError(msg)
    contents = McapContents(path=path, size=size)
    if size >= 17:
        op, length = _HEAD.unpack_from(buf, 8)
        try:
            profile, _ = _prefixed(memoryview(buf)[17:17 + length], 0)
        except (struct.error, UnicodeDecodeError):
            op = -1
        if op == _OP_HEADER and 17 + length <= size:
            contents.profile = profile
        else:
            buf.close()
            msg = f"{path} is truncated or corrupt: no MCAP header record"
            raise BagError(msg)
    try:
        summary_ok = _read_summary(buf, contents)
    except (ValueError, struct.error, UnicodeDecodeError):
        summary_ok = False
    if not summary_ok:
        profile = contents.profile
        contents = McapContents(path=path, size=size, profile=profile)
        _scan(buf, contents)
        if profile and not contents.problems:
            contents.problems.append("summary section unreadable; data section scanned")
    return contents, buf
