"""BagWriter: round trips, and byte/record compatibility with what rosbag2 Jazzy writes.

The reference layout is the one rosbag2 Jazzy writes (``rosbag2_cpp`` sequential writer,
``rosbag2_storage`` ``yaml.hpp``) and the real rosbag2 bag
``bag_with_topics_and_service_events`` of the shared test data (metadata v8,
libmcap): same record kinds, channel metadata keys, schema encoding and text layout.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
import yaml
from mcap.records import Channel, Chunk, Header, Metadata, Schema
from mcap.stream_reader import StreamReader

from rotorcm.bag import BagWriter, Compression
from rotorcm.bag.metadata import BagMetadata
from rotorcm.bag.qos import parse_offers
from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import SENSOR_OFFER, write_synthetic_bag
from rotorcm.errors import BagError
from rotorcm.messages import SHAFT_TYPE, VIBRATION_TYPE
from rotorcm.paths import shared_dir
from rotorcm.typestore import serialize, typestore

ROSBAG2 = shared_dir() / "data" / "rosbag2"
REF_BAG = ROSBAG2 / "bag_with_topics_and_service_events"


def _records(path: Path, emit_chunks: bool = False) -> list:
    with path.open("rb") as f:
        return list(StreamReader(f, emit_chunks=emit_chunks).records)


def _string_raw(text: str) -> bytes:
    cls = typestore().types["std_msgs/msg/String"]
    return serialize(cls(data=text), "std_msgs/msg/String")


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A closed synthetic bag (vibration + shaft, sensor-data offers) and what went in."""
    path = tmp_path_factory.mktemp("w") / "syn"
    written = write_synthetic_bag(path, 40, custom_data={"rotorcm.sim_params": '{"a": 1}'})
    return path, written


@pytest.mark.parametrize("mode", list(Compression))
def test_roundtrip_every_compression(mode, tmp_path):
    """Topic, type, QoS, log/publish time (ns) and payload bytes read back unchanged."""
    path = tmp_path / "bag"
    written = write_synthetic_bag(path, 30, compression=mode, samples_per_block=64)
    with BagReader(path) as r:
        got = list(r.messages())
        assert r.finished
        assert r.topics["/rotor/vibration/displacement"].msgtype == VIBRATION_TYPE
        assert r.topics["/rotor/shaft/reference"].offered_qos == (SENSOR_OFFER,)
    assert [(m.topic, m.log_time_ns, m.raw) for m in got] == written
    assert all(m.publish_time_ns == m.log_time_ns for m in got)
    chunks = [r for r in _records(path / "bag_0.mcap", emit_chunks=True) if isinstance(r, Chunk)]
    assert {c.compression for c in chunks} == {"" if mode is Compression.NONE else mode.value}


def test_publish_time_and_raw_bytes_kept(tmp_path):
    """publish_time is stored separately; non-zero padding bytes in the CDR survive."""
    raw = bytearray(_string_raw("abc"))
    raw += b"\xaa\xbb\xcc"  # garbage padding as Fast-CDR may leave it
    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/s", "std_msgs/msg/String")
        w.write("/s", 2_000, raw, publish_time_ns=1_500)
    with BagReader(tmp_path / "b") as r:
        (m,) = list(r.messages())
    assert (m.log_time_ns, m.publish_time_ns, m.raw) == (2_000, 1_500, bytes(raw))


def test_file_layout_matches_rosbag2(synthetic):
    """``<dir>/metadata.yaml`` + ``<dir>_0.mcap``; MCAP header profile ros2."""
    path, _ = synthetic
    assert sorted(p.name for p in path.iterdir()) == ["metadata.yaml", "syn_0.mcap"]
    header = _records(path / "syn_0.mcap")[0]
    assert isinstance(header, Header) and header.profile == "ros2"
    ref_header = _records(REF_BAG / "bag_with_topics_and_service_events.mcap")[0]
    assert ref_header.profile == header.profile


def test_metadata_yaml_fields_match_rosbag2(synthetic):
    """Same key set and order as rosbag2 (v8 reference + v9's ros_distro), version 9."""
    path, written = synthetic
    ours = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    ref = yaml.safe_load((REF_BAG / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(ours) == list(ref)
    assert ours["version"] == 9 and ours["ros_distro"] == "jazzy"
    assert ours["storage_identifier"] == "mcap"
    assert ours["relative_file_paths"] == ["syn_0.mcap"]
    assert ours["message_count"] == len(written) == ours["files"][0]["message_count"]
    stamps = [t for _, t, _ in written]
    assert ours["starting_time"]["nanoseconds_since_epoch"] == min(stamps)
    assert ours["duration"]["nanoseconds"] == max(stamps) - min(stamps)
    topic = ours["topics_with_message_count"][0]
    assert list(topic) == list(ref["topics_with_message_count"][0])
    assert list(topic["topic_metadata"]) == list(ref["topics_with_message_count"][0]
                                                 ["topic_metadata"])
    offers = topic["topic_metadata"]["offered_qos_profiles"]
    assert isinstance(offers, list)  # v9: a list with string enums
    assert offers[0]["reliability"] == "best_effort" and offers[0]["history"] == "unknown"
    assert offers[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert ours["custom_data"] == {"rotorcm.sim_params": '{"a": 1}'}
    assert ours["compression_format"] == "" and ours["compression_mode"] == ""


def test_metadata_text_layout_matches_yaml_cpp():
    """Re-emitting rosbag2's own v8 metadata gives its text back (QoS field aside)."""
    meta = BagMetadata.from_node(yaml.safe_load((REF_BAG / "metadata.yaml").read_text()))
    ours = meta.file_text().splitlines()
    ref = (REF_BAG / "metadata.yaml").read_text().splitlines()
    # v8 stores offered_qos_profiles as one quoted string; v9 (ours) as a block list
    keep = [line for line in ref if "offered_qos_profiles" not in line]
    mine = [line for line in ours if not line.startswith(" " * 10)
            and "offered_qos_profiles" not in line]
    assert mine == keep


def test_schemas_are_ros2msg_with_dependencies(synthetic):
    """Schema name pkg/msg/Type, encoding ros2msg, dependency blocks with MSG: headers."""
    path, _ = synthetic
    schemas = {r.name: r for r in _records(path / "syn_0.mcap") if isinstance(r, Schema)}
    assert set(schemas) == {VIBRATION_TYPE, SHAFT_TYPE}
    text = schemas[VIBRATION_TYPE].data.decode()
    assert schemas[VIBRATION_TYPE].encoding == "ros2msg"
    sep = "\n" + "=" * 80 + "\n"
    blocks = text.split(sep)
    root = blocks[0].splitlines()
    assert "std_msgs/Header header" in root and "uint8 QUANTITY_FORCE=3" in root
    assert [b.splitlines()[0] for b in blocks[1:]] == ["MSG: std_msgs/Header",
                                                       "MSG: builtin_interfaces/Time"]
    ref = next(r for r in _records(ROSBAG2 / "cdr_test" / "cdr_test_0.mcap")
           if isinstance(r, Schema) and r.name == "test_msgs/msg/Arrays")
    assert ref.encoding == "ros2msg" and sep + "MSG: test_msgs/BasicTypes\n" in ref.data.decode()


def test_channel_metadata_matches_rosbag2(synthetic):
    """cdr channels with offered_qos_profiles (v9 YAML) and topic_type_hash, as rosbag2."""
    path, _ = synthetic
    ours = [r for r in _records(path / "syn_0.mcap") if isinstance(r, Channel)]
    ref = [r for r in _records(REF_BAG / "bag_with_topics_and_service_events.mcap")
           if isinstance(r, Channel)]
    assert {c.message_encoding for c in ours} == {"cdr"} == {c.message_encoding for c in ref}
    assert all(set(c.metadata) == set(ref[0].metadata) for c in ours)
    for c in ours:
        assert parse_offers(c.metadata["offered_qos_profiles"]) == (SENSOR_OFFER,)
        assert "reliability: best_effort" in c.metadata["offered_qos_profiles"]
        assert c.metadata["topic_type_hash"].startswith("RIHS01_")


def test_rosbag2_metadata_record(synthetic):
    """A ``rosbag2`` record with serialized_metadata (= metadata.yaml without top key)."""
    path, _ = synthetic
    records = [r for r in _records(path / "syn_0.mcap") if isinstance(r, Metadata)]
    ref = [r for r in _records(REF_BAG / "bag_with_topics_and_service_events.mcap")
           if isinstance(r, Metadata)]
    assert [r.name for r in records] == [r.name for r in ref] == ["rosbag2", "rosbag2"]
    assert set(records[-1].metadata) == {"serialized_metadata"}
    top = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert yaml.safe_load(records[-1].metadata["serialized_metadata"]) == top


def _installed_hash(msgtype: str) -> str:
    pkg, _, name = msgtype.partition("/msg/")
    path = Path(sys.prefix) / "share" / pkg / "msg" / f"{name}.json"
    return json.loads(path.read_text())["type_hashes"][0]["hash_string"]


def test_type_hashes_equal_installed_interfaces(synthetic, tmp_path):
    """topic_type_hash equals the rosidl-generated hash that rclpy uses."""
    path, _ = synthetic
    with BagReader(path) as r:
        for info in r.topics.values():
            assert info.type_hash == _installed_hash(info.msgtype)
    with BagWriter(tmp_path / "t") as w:
        for t in ("std_msgs/msg/String", "test_msgs/msg/Arrays",
                  "diagnostic_msgs/msg/DiagnosticArray"):
            w.add_topic("/" + t.replace("/", "_"), t)
    with BagReader(tmp_path / "t") as r:
        for info in r.topics.values():
            assert info.type_hash == _installed_hash(info.msgtype), info.msgtype


def test_rosbags_reader_reads_every_message(synthetic):
    """rosbags' own Reader opens the bag and decodes every message."""
    from rosbags.rosbag2 import Reader

    path, written = synthetic
    store = typestore()
    with Reader(path) as reader:
        got = [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]
        for c, _, raw in reader.messages():
            store.deserialize_cdr(raw, c.msgtype)
        assert {c.topic: c.msgcount for c in reader.connections} == {
            "/rotor/vibration/displacement": 40, "/rotor/shaft/reference": 40}
    assert got == written


def test_mcap_ros2_reader_decodes_every_message(synthetic):
    """mcap_ros2 decodes every message from the embedded ros2msg schemas alone."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path, written = synthetic
    with (path / "syn_0.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = [m for *_, m in reader.iter_decoded_messages()]
    assert len(decoded) == len(written)
    first = decoded[0]
    assert first.samples_per_channel * len(first.channel_names) == len(first.samples)


def test_empty_bag_is_valid(tmp_path):
    """A bag closed with no messages reads back as finished and empty."""
    with BagWriter(tmp_path / "e") as w:
        w.add_topic("/s", "std_msgs/msg/String", (SENSOR_OFFER,))
    with BagReader(tmp_path / "e") as r:
        assert r.finished and r.message_count == 0 and list(r.messages()) == []
        assert r.topics["/s"].count == 0


def test_writer_errors(tmp_path):
    """Existing path, bad compression, chunk size, unknown topic, type clash, non-str data."""
    (tmp_path / "exists").mkdir()
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path / "exists")
    with pytest.raises(BagError, match="invalid compression 'bz2'"):
        BagWriter(tmp_path / "x", compression="bz2")
    with pytest.raises(BagError, match="chunk_size"):
        BagWriter(tmp_path / "y", chunk_size=10)
    with pytest.raises(BagError, match="str to str"):
        BagWriter(tmp_path / "z", custom_data={"a": 1})
    with BagWriter(tmp_path / "ok") as w:
        w.add_topic("/s", "std_msgs/msg/String")
        assert w.add_topic("/s", "std_msgs/msg/String") == 1
        with pytest.raises(BagError, match="already registered as std_msgs/msg/String"):
            w.add_topic("/s", "std_msgs/msg/Bool")
        with pytest.raises(BagError, match="not registered"):
            w.write("/nope", 1, b"")
        with pytest.raises(BagError, match=">= 0 ns"):
            w.write("/s", -1, _string_raw("x"))
    with pytest.raises(BagError, match="already closed"):
        w.write("/s", 1, _string_raw("x"))


def test_unknown_type_gets_empty_schema(tmp_path, caplog):
    """A type with no installed definition is recorded with an empty schema (as rosbag2)."""
    with BagWriter(tmp_path / "u") as w:
        w.add_topic("/u", "nope_msgs/msg/Missing")
        w.write("/u", 5, b"\x00\x01\x00\x00")
    assert "no message definition found for nope_msgs/msg/Missing" in caplog.text
    schema = next(r for r in _records(tmp_path / "u" / "u_0.mcap") if isinstance(r, Schema))
    assert (schema.name, schema.encoding, schema.data) == ("nope_msgs/msg/Missing", "", b"")


def test_bag_package_does_not_import_rclpy():
    """rotorcm.bag is usable without ROS: importing it never loads rclpy."""
    import subprocess

    code = ("import sys, rotorcm.bag, rotorcm.bag.synthetic, rotorcm.bag.repair; "
            "sys.exit('rclpy' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
