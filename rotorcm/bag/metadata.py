"""rosbag2 ``metadata.yaml`` (version 9, Jazzy) and its YAML text layout.

rosbag2 writes ``metadata.yaml`` and the ``serialized_metadata`` of the MCAP
``rosbag2`` metadata record with yaml-cpp's emitter: block style, two-space indent,
sequences indented under their key, ``""`` for empty strings, ``~`` for an empty map,
and no trailing newline. :func:`emit_yaml` reproduces that layout so files written
here are textually like rosbag2's. Reading accepts versions 1–9 (v≤8 store the QoS
offers as one YAML string, v9 as a list); any other version is refused with a BagError
naming the supported range (a newer rosbag2 may change the meaning of the fields).

References
----------
.. [1] ros2/rosbag2 ``rosbag2_storage/include/rosbag2_storage/yaml.hpp`` and
   ``bag_metadata.hpp`` (jazzy, ``version = 9``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rotorcm.bag.qos import QosProfile, offers_to_list, parse_offers
from rotorcm.errors import BagError

__all__ = [
    "METADATA_FILE",
    "METADATA_VERSION",
    "MIN_METADATA_VERSION",
    "ROS_DISTRO",
    "TIME_MAX_NS",
    "BagMetadata",
    "FileEntry",
    "TopicEntry",
    "emit_yaml",
    "read_metadata_file",
]

METADATA_FILE = "metadata.yaml"
METADATA_VERSION = 9
#: oldest ``metadata.yaml`` version read (rosbag2's first); ``METADATA_VERSION`` is the newest
MIN_METADATA_VERSION = 1
ROS_DISTRO = "jazzy"
#: ``time_point::max()``: rosbag2's starting_time of a bag without messages
TIME_MAX_NS = 9223372036854775807
_TOP_KEY = "rosbag2_bagfile_information"
_PLAIN = re.compile(r"^[A-Za-z0-9_/][A-Za-z0-9_/.\-]*$")


# ----------------------------------------------------------------------------- emitter
def _scalar(value: Any) -> str:
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    text = str(value)
    if text and _PLAIN.match(text):
        try:
            if yaml.safe_load(text) == text:
                return text
        except yaml.YAMLError:
            pass
    return json.dumps(text)  # a JSON string is a valid YAML double-quoted scalar


def _is_empty_container(value: Any) -> bool:
    return isinstance(value, (dict, list)) and not value


def _emit(value: Any, indent: int, out: list[str], prefix: str) -> None:
    """Append lines for ``value``; ``prefix`` is the text before the first line's content."""
    pad = " " * indent
    if isinstance(value, dict):
        if not value:
            out.append(prefix + "~" if prefix else pad + "~")
            return
        first = True
        for key, item in value.items():
            lead = prefix if (first and prefix) else pad
            first = False
            head = f"{lead}{_scalar(key)}:"
            if isinstance(item, dict) and item:
                out.append(head)
                _emit(item, indent + 2, out, "")
            elif isinstance(item, list) and item:
                out.append(head)
                _emit(item, indent + 2, out, "")
            elif isinstance(item, list):
                out.append(head)
                out.append(" " * (indent + 2) + "[]")
            else:
                out.append(f"{head} {_scalar(None if _is_empty_container(item) else item)}")
        return
    if isinstance(value, list):
        if not value:
            out.append((prefix or pad) + "[]")
            return
        for i, item in enumerate(value):
            lead = (prefix if i == 0 and prefix else pad) + "- "
            if isinstance(item, (dict, list)) and item:
                _emit(item, indent + 2, out, lead)
            else:
                out.append(lead + _scalar(None if _is_empty_container(item) else item))
        return
    out.append((prefix or pad) + _scalar(value))


def emit_yaml(node: Any) -> str:
    """YAML text of ``node`` (dicts, lists, scalars) in yaml-cpp's block layout.

    >>> print(emit_yaml({"a": {"b": 1}, "c": ["x"], "d": "", "e": {}}))
    a:
      b: 1
    c:
      - x
    d: ""
    e: ~
    """
    out: list[str] = []
    _emit(node, 0, out, "")
    return "\n".join(out)


# ----------------------------------------------------------------------------- records
@dataclass
class TopicEntry:
    """One ``topics_with_message_count`` item."""

    name: str
    msgtype: str
    serialization_format: str = "cdr"
    offered_qos: tuple[QosProfile, ...] = ()
    type_hash: str = ""
    message_count: int = 0

    def to_node(self) -> dict[str, Any]:
        """v9 mapping."""
        return {
            "topic_metadata": {
                "name": self.name,
                "type": self.msgtype,
                "serialization_format": self.serialization_format,
                "offered_qos_profiles": offers_to_list(self.offered_qos),
                "type_description_hash": self.type_hash,
            },
            "message_count": int(self.message_count),
        }


@dataclass
class FileEntry:
    """One ``files`` item (times in ns)."""

    path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int

    def to_node(self) -> dict[str, Any]:
        """v9 mapping."""
        return {
            "path": self.path,
            "starting_time": {"nanoseconds_since_epoch": int(self.starting_time_ns)},
            "duration": {"nanoseconds": int(self.duration_ns)},
            "message_count": int(self.message_count),
        }


@dataclass
class BagMetadata:
    """Content of ``metadata.yaml`` (times in ns since the epoch of the recording clock)."""

    version: int = METADATA_VERSION
    storage_identifier: str = "mcap"
    duration_ns: int = 0
    starting_time_ns: int = TIME_MAX_NS
    message_count: int = 0
    topics: list[TopicEntry] = field(default_factory=list)
    compression_format: str = ""
    compression_mode: str = ""
    relative_file_paths: list[str] = field(default_factory=list)
    files: list[FileEntry] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = ROS_DISTRO

    def to_node(self) -> dict[str, Any]:
        """Mapping in rosbag2's key order [1]_."""
        return {
            "version": self.version,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": int(self.duration_ns)},
            "starting_time": {"nanoseconds_since_epoch": int(self.starting_time_ns)},
            "message_count": int(self.message_count),
            "topics_with_message_count": [t.to_node() for t in self.topics],
            "compression_format": self.compression_format,
            "compression_mode": self.compression_mode,
            "relative_file_paths": list(self.relative_file_paths),
            "files": [f.to_node() for f in self.files],
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": self.ros_distro,
        }

    def serialized(self) -> str:
        """``serialized_metadata`` of the MCAP ``rosbag2`` record (no top-level key)."""
        return emit_yaml(self.to_node())

    def file_text(self) -> str:
        """Text of ``metadata.yaml``."""
        return emit_yaml({_TOP_KEY: self.to_node()})

    @classmethod
    def from_node(cls, node: Any, *, source: str = "metadata") -> BagMetadata:
        """Parse a (possibly older-version) mapping; raises BagError naming ``source``.

        Raises
        ------
        BagError
            Not a rosbag2 metadata mapping, ``custom_data`` not a map, or a malformed field; the
            message names ``source``.
        """
        if isinstance(node, dict) and _TOP_KEY in node:
            node = node[_TOP_KEY]
        if not isinstance(node, dict):
            msg = f"{source}: not a rosbag2 metadata mapping"
            raise BagError(msg)
        try:
            version = _version(node.get("version", 1), source)
            topics = [_topic(item, version) for item in node.get("topics_with_message_count")
                      or []]
            files = [FileEntry(path=str(f["path"]),
                               starting_time_ns=int(f["starting_time"]["nanoseconds_since_epoch"]),
                               duration_ns=int(f["duration"]["nanoseconds"]),
                               message_count=int(f["message_count"]))
                     for f in node.get("files") or []]
            custom = node.get("custom_data") or {}
            if not isinstance(custom, dict):
                msg = f"{source}: custom_data must be a map, got {type(custom).__name__}"
                raise BagError(msg)
            return cls(
                version=version,
                storage_identifier=str(node.get("storage_identifier", "")),
                duration_ns=int(node["duration"]["nanoseconds"]),
                starting_time_ns=int(node["starting_time"]["nanoseconds_since_epoch"]),
                message_count=int(node.get("message_count", 0)),
                topics=topics,
                compression_format=str(node.get("compression_format") or ""),
                compression_mode=str(node.get("compression_mode") or ""),
                relative_file_paths=[str(p) for p in node.get("relative_file_paths") or []],
                files=files,
                custom_data={str(k): str(v) for k, v in custom.items()},
                ros_distro=str(node.get("ros_distro") or ""),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            msg = f"{source}: malformed rosbag2 metadata ({type(exc).__name__}: {exc})"
            raise BagError(msg) from None


def _version(value: Any, source: str) -> int:
    """The metadata version, checked against the supported range (raises BagError)."""
    if isinstance(value, bool) or not isinstance(value, int | str):
        msg = f"{source}: metadata version {value!r} is not an integer"
        raise BagError(msg)
    try:
        version = int(value)
    except ValueError:
        msg = f"{source}: metadata version {value!r} is not an integer"
        raise BagError(msg) from None
    if not MIN_METADATA_VERSION <= version <= METADATA_VERSION:
        msg = (f"{source}: unsupported rosbag2 metadata version {version}; supported "
               f"{MIN_METADATA_VERSION}..{METADATA_VERSION} (ROS 2 up to {ROS_DISTRO})")
        raise BagError(msg)
    return version


def _topic(item: Any, version: int) -> TopicEntry:
    meta = item["topic_metadata"]
    offers = parse_offers(meta.get("offered_qos_profiles")) if version >= 4 else ()
    return TopicEntry(
        name=str(meta["name"]),
        msgtype=str(meta["type"]),
        serialization_format=str(meta.get("serialization_format", "cdr")),
        offered_qos=offers,
        type_hash=str(meta.get("type_description_hash") or ""),
        message_count=int(item.get("message_count", 0)),
    )


def read_metadata_file(path: Path) -> BagMetadata:
    """Parse ``metadata.yaml`` at ``path``.

    Raises
    ------
    BagError
        If the file is not YAML or not rosbag2 metadata.
    """
    try:
        node = yaml.safe_load(path.read_text("utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"cannot read {path}: {exc}"
        raise BagError(msg) from None
    except yaml.YAMLError as exc:
        msg = f"{path} is not valid YAML: {str(exc).splitlines()[0]}"
        raise BagError(msg) from None
    return BagMetadata.from_node(node, source=str(path))
