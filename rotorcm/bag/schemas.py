"""Message definitions and type hashes for MCAP schemas (no rclpy).

rosbag2's recorder takes a topic's ``.msg`` text from the installed interface package
(``<prefix>/share/<pkg>/msg/<Type>.msg``) and appends every dependency [1]_. Here the
suite's typestore (:mod:`rotorcm.typestore`: Jazzy standard types + ``rotorcm_msgs``)
answers first; a type it does not know is loaded from the installed ``.msg`` files
(with its dependencies) and registered, so any interface installed in the venv can be
recorded. A type found nowhere gets an empty schema, as rosbag2 does.

References
----------
.. [1] ros2/rosbag2 ``rosbag2_cpp/src/rosbag2_cpp/message_definitions/
   local_message_definition_source.cpp`` (jazzy).
"""

from __future__ import annotations

import functools
import json
import logging
import math
import re
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import TypesysError

from rotorcm.typestore import deserialize, msgdef, serialize, type_hash, typestore

__all__ = [
    "Schema",
    "decoder_for",
    "ensure_type",
    "installed_type_hash",
    "register_schema",
    "schema_for",
    "share_dirs",
    "upgrade",
    "upgrader_for",
]

_log = logging.getLogger("rotorcm.bag")
_lock = threading.Lock()
_PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring", "time", "duration",
}


class Schema(NamedTuple):
    """MCAP schema of one message type."""

    name: str          #: full ``pkg/msg/Type``
    encoding: str      #: ``"ros2msg"`` or ``""`` when no definition was found
    data: str          #: root text + dependency blocks
    type_hash: str     #: ``RIHS01_…`` or ``""``


def share_dirs() -> list[Path]:
    """Install prefixes' ``share`` folders searched for ``.msg`` files (venv first)."""
    return [Path(sys.prefix) / "share"]


def _find_msg(msgtype: str) -> Path | None:
    pkg, _, name = msgtype.partition("/msg/")
    for share in share_dirs():
        path = share / pkg / "msg" / f"{name}.msg"
        if path.is_file():
            return path
    return None


def installed_type_hash(msgtype: str) -> str:
    """RIHS01 hash from the installed ``share/<pkg>/msg/<Type>.json`` (what rclpy uses), or ''."""
    pkg, _, name = msgtype.partition("/msg/")
    for share in share_dirs():
        path = share / pkg / "msg" / f"{name}.json"
        try:
            hashes = json.loads(path.read_text("utf-8"))["type_hashes"]
        except (OSError, ValueError, KeyError, TypeError):
            continue
        for item in hashes:
            if item.get("type_name") == msgtype:
                return str(item["hash_string"])
    return ""


def _dependencies(text: str, pkg: str) -> set[str]:
    deps = set()
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line.split()[0]:
            continue
        token = line.split()[0]
        if len(line.split()) >= 2 and "=" in line.split()[1]:
            continue  # constant
        base = re.sub(r"(\[.*\]|<=\d+)$", "", token)
        base = re.sub(r"<=\d+", "", base)
        if base in _PRIMITIVES:
            continue
        if "/" in base:
            dpkg, _, dname = base.rpartition("/")
            dpkg = dpkg.removesuffix("/msg")
        else:
            dpkg, dname = pkg, base
        deps.add(f"{dpkg}/msg/{dname}")
    return deps


def ensure_type(msgtype: str) -> bool:
    """Make ``msgtype`` known to the typestore, loading installed ``.msg`` files if needed.

    Returns
    -------
    bool
        True if the type (and all its dependencies) is now registered.
    """
    store = typestore()
    if msgtype in store.fielddefs:
        return True
    if "/msg/" not in msgtype:
        return False
    with _lock:
        pending: dict[str, str] = {}
        todo = [msgtype]
        while todo:
            name = todo.pop()
            if name in store.fielddefs or name in pending:
                continue
            path = _find_msg(name)
            if path is None:
                return False
            text = path.read_text("utf-8")
            pending[name] = text
            todo.extend(_dependencies(text, name.partition("/")[0]))
        types = {}
        try:
            for name, text in pending.items():
                types.update(get_types_from_msg(text, name))
            store.register(types)
        except TypesysError as exc:
            _log.warning("cannot register %s from installed .msg files: %s", msgtype,
                         str(exc).splitlines()[0])
            return False
    return msgtype in store.fielddefs


_SEPARATOR = re.compile(r"\n={80}\nMSG: ([^\n]+)\n")


def _sections(schema: Schema) -> dict[str, str]:
    """``{full type name: ros2msg text}`` of a schema's root and dependency blocks."""
    parts = _SEPARATOR.split(schema.data)
    sections = {schema.name: parts[0]}
    for name, text in zip(parts[1::2], parts[2::2], strict=True):
        pkg, _, typ = name.rpartition("/")
        full = f"{pkg.removesuffix('/msg')}/msg/{typ}" if "/" in name else name
        sections.setdefault(full, text)
    return sections


def register_schema(schema: Schema) -> bool:
    """Make ``schema.name`` decodable from a bag's own ``ros2msg`` text, if not known yet.

    Used for types that are not installed (e.g. ``rosbag2_interfaces`` from a rosbag2
    bag). Returns True if the type is known afterwards.
    """
    if ensure_type(schema.name):
        return True
    if schema.encoding != "ros2msg" or not schema.data.strip() or "/msg/" not in schema.name:
        return False
    sections = _sections(schema)
    store = typestore()
    with _lock:
        types = {}
        try:
            for name, text in sections.items():
                if name not in store.fielddefs:
                    types.update(get_types_from_msg(text, name))
            store.register(types)
        except TypesysError as exc:
            _log.warning("cannot use the stored definition of %s: %s", schema.name,
                         str(exc).splitlines()[0])
            return False
    return schema.name in store.fielddefs


def schema_for(msgtype: str) -> Schema:
    """Schema (ros2msg text with dependencies) and RIHS01 hash of ``msgtype``.

    The hash is the installed interface's (``share/<pkg>/msg/<Type>.json``, equal to
    rclpy's ``topic_type_hash``) when present, else the one rosbags computes.

    A type without an installed definition gets ``encoding=""`` and empty data, as
    rosbag2 writes it, and a warning is logged.
    """
    if ensure_type(msgtype):
        digest = installed_type_hash(msgtype) or type_hash(msgtype)
        return Schema(msgtype, "ros2msg", msgdef(msgtype), digest)
    _log.warning("no message definition found for %s; writing an empty schema", msgtype)
    return Schema(msgtype, "", "", "")


def _stored_types(schema: Schema) -> dict[str, Any] | None:
    """Field definitions of every type in a schema's ``ros2msg`` text (None: unparsable)."""
    types: dict[str, Any] = {}
    try:
        for name, text in _sections(schema).items():
            types.update(get_types_from_msg(text, name))
    except (TypesysError, ValueError):
        return None
    return types


@functools.lru_cache(maxsize=32)
def _private_store(name: str, data: str) -> Any:
    """A Jazzy typestore with a bag's own definitions of ``name`` and its dependencies
    (cached per schema text); raises TypesysError when they conflict with Jazzy's."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = _stored_types(Schema(name, "ros2msg", data, "")) or {}
    store.register({k: v for k, v in types.items()
                    if k not in store.fielddefs or store.fielddefs[k] != v})
    return store


def decoder_for(schema: Schema) -> tuple[Callable[[bytes], Any] | None, str]:
    """How to decode a topic's CDR payloads: ``(decode, note)``.

    The current typestore's type when the bag's own ``ros2msg`` text defines the same
    fields (or the bag has no text, or the type is known only from that text,
    :func:`register_schema`); when the text differs (a bag recorded before a message
    gained fields, e.g. ``FaultHypothesis`` before issue 16), the bag's own definition in
    a private typestore: the messages then have the fields they were recorded with, never
    the current layout laid over older bytes. ``note`` says so ("" otherwise).

    Returns
    -------
    decode, note : callable(bytes) -> message or None, str
        None (and why) when the type cannot be resolved.
    """
    name = schema.name
    stored = (_stored_types(schema) if schema.encoding == "ros2msg" and schema.data.strip()
              else None)
    if stored is None or not ensure_type(name):
        if not register_schema(schema):
            return None, f"unknown message type {name!r}"
        return (lambda raw: deserialize(raw, name)), ""
    current = typestore().fielddefs
    differ = sorted(k for k, v in stored.items() if k in current and current[k] != v)
    if not differ:
        return (lambda raw: deserialize(raw, name)), ""
    try:
        store = _private_store(name, schema.data)
    except TypesysError as exc:
        return None, (f"the bag's definition of {', '.join(differ)} differs from the current "
                      f"one and cannot be used ({str(exc).splitlines()[0]})")
    return ((lambda raw: store.deserialize_cdr(bytes(raw), name)),
            f"the bag's definition of {', '.join(differ)} differs from the current one "
            "(recorded with another version); decoded with the bag's own definition")


_NUMPY = {"bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8,
          "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32,
          "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
          "float32": np.float32, "float64": np.float64}


def _scalar_default(base: str) -> Any:
    if base in ("float32", "float64"):
        return math.nan
    if base in ("string", "wstring"):
        return ""
    return False if base == "bool" else 0


def _default(kind: Any) -> Any:
    """The value of a field a recording did not have (current typestore layout ``kind``)."""
    node, detail = kind
    if node == Nodetype.BASE:
        return _scalar_default(detail[0])
    if node == Nodetype.NAME:
        return upgrade(None, detail)
    sub, n = detail
    if node == Nodetype.SEQUENCE:
        n = 0
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY:
        fill = math.nan if sub[1][0] in ("float32", "float64") else 0
        return np.full(n, fill, dtype=_NUMPY[sub[1][0]])
    return [_default(sub) for _ in range(n)]


def _carried(value: Any, kind: Any) -> Any:
    node, detail = kind
    if node == Nodetype.NAME:
        return upgrade(value, detail)
    if node in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.NAME:
        return [upgrade(v, detail[0][1]) for v in value]
    return value


def upgrade(msg: Any, msgtype: str) -> Any:
    """``msg``, decoded with another definition of ``msgtype`` (an older bag's), as a
    message of the current typestore: fields of the same name are carried over (nested
    messages likewise), fields the recording did not have get NaN (floats), 0, ``""``,
    False or empty sequences, and fields it has that the current definition dropped are
    left out. ``msg`` None gives the message with every field at that default.

    Raises
    ------
    KeyError
        ``msgtype`` is not in the current typestore.
    """
    store = typestore()
    _consts, fields = store.fielddefs[msgtype]
    values = {name: (_carried(getattr(msg, name), kind)
                     if msg is not None and hasattr(msg, name) else _default(kind))
              for name, kind in fields}
    return store.types[msgtype](**values)


def upgrader_for(schema: Schema) -> tuple[Callable[[bytes], bytes] | None, str]:
    """How to turn a topic's recorded CDR payloads into the current layout of its type (for
    a player or a bridge that hands them on as the current type): ``(convert, note)``.

    ``(None, "")`` when the payloads are already of the current layout (the bag's
    definition is the current one, or it has none); ``(convert, note)`` when the bag defines
    the type differently (:func:`decoder_for`): ``convert`` decodes a payload with the
    bag's own definition and re-encodes it as the current type (:func:`upgrade`);
    ``(None, reason)`` when the bag's definition cannot be used (the topic must be skipped,
    never handed on as misparsed bytes).
    """
    decode, note = decoder_for(schema)
    if decode is None:
        return None, note
    if not note:
        return None, ""
    name = schema.name

    def convert(raw: bytes) -> bytes:
        return serialize(upgrade(decode(raw), name), name)

    return convert, (f"{note}; re-encoded as the current {name} (fields the recording "
                     "lacks are NaN / empty)")
