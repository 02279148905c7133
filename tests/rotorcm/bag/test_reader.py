"""BagReader: the five rosbag2-written bags, split bags, recovery and damaged input."""

from __future__ import annotations

import logging
import os
import shutil

import pytest
import yaml

from rotorcm.bag import BagWriter
from rotorcm.bag.qos import Durability, History, Reliability
from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.errors import BagError
from rotorcm.paths import shared_dir

ROSBAG2 = shared_dir() / "data" / "rosbag2"
SHARED_BAGS = ["talker", "bag_with_topics_and_service_events", "cdr_test", "wbag", "convert_a"]


def _declared(path):
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {t["topic_metadata"]["name"]: (t["topic_metadata"]["type"], t["message_count"])
            for t in meta["topics_with_message_count"]}, meta["message_count"]


@pytest.mark.parametrize("name", SHARED_BAGS)
def test_reads_every_rosbag2_bag(name):
    """Topics, types and counts equal metadata.yaml; all messages come out in log-time order."""
    path = ROSBAG2 / name
    topics, total = _declared(path)
    with BagReader(path) as r:
        assert r.finished
        assert {n: (t.msgtype, t.count) for n, t in r.topics.items()} == topics
        msgs = list(r.messages())
    assert len(msgs) == total == r.message_count
    stamps = [m.log_time_ns for m in msgs]
    assert stamps == sorted(stamps)
    per_topic = {n: sum(m.topic == n for m in msgs) for n in topics}
    assert per_topic == {n: c for n, (_, c) in topics.items()}


def test_split_bag_reads_all_files_in_order():
    """wbag is split over five files; every file is read and the stream is time ordered."""
    with BagReader(ROSBAG2 / "wbag") as r:
        assert [p.name for p in r.files] == [f"wbag_{i}.mcap" for i in range(5)]
        msgs = list(r.messages(topics=["AAA"]))
    assert len(msgs) == 804
    assert all(m.topic == "AAA" for m in msgs)


def test_v8_string_qos_with_int_enums():
    """metadata v8 offered_qos_profiles (one YAML string, ints) parse to the right policies."""
    with BagReader(ROSBAG2 / "bag_with_topics_and_service_events") as r:
        (offer,) = r.topics["/test_topic1"].offered_qos
        assert offer.history is History.UNKNOWN
        assert offer.reliability is Reliability.RELIABLE
        assert offer.durability is Durability.VOLATILE
        assert offer.deadline == (9223372036, 854775807)
        assert r.topics["/test_topic1"].type_hash.startswith("RIHS01_eee555")
        assert r.metadata is not None and r.metadata.version == 8


def test_unknown_types_are_skipped_with_a_warning(caplog):
    """rosbag2_interfaces (not installed) and srv event types: warning, rest decodes."""
    with caplog.at_level(logging.WARNING, logger="rotorcm.bag"), \
            BagReader(ROSBAG2 / "bag_with_topics_and_service_events") as r:
        decoded = list(r.decoded())
    assert {t for t, _, _ in decoded} == {"/test_topic1", "/test_topic2"}
    assert "/test_service1/_service_event: unknown message type" in caplog.text
    assert decoded[0][2].string_value_default1 == "Hello world!"


def test_stored_schema_decodes_uninstalled_type(tmp_path):
    """A type known only from the bag's schema text is decoded from that text."""
    import rosbags.typesys as ts

    text = "int32 a\nfoo_msgs/Inner inner\n" + "=" * 80 + "\nMSG: foo_msgs/Inner\nfloat64 x\n"
    store = ts.get_typestore(ts.Stores.EMPTY)
    store.register(ts.get_types_from_msg("float64 x", "foo_msgs/msg/Inner"))
    store.register(ts.get_types_from_msg("int32 a\nfoo_msgs/Inner inner", "foo_msgs/msg/Outer"))
    Outer, Inner = store.types["foo_msgs/msg/Outer"], store.types["foo_msgs/msg/Inner"]
    raw = bytes(store.serialize_cdr(Outer(a=7, inner=Inner(x=2.5)), "foo_msgs/msg/Outer"))
    from rotorcm.bag.schemas import Schema

    with BagWriter(tmp_path / "f") as w:
        w.add_topic("/o", "foo_msgs/msg/Outer",
                    schema=Schema("foo_msgs/msg/Outer", "ros2msg", text, ""))
        w.write("/o", 1, raw)
    with BagReader(tmp_path / "f") as r:
        ((topic, t, msg),) = list(r.decoded())
    assert (topic, t, msg.a, msg.inner.x) == ("/o", 1, 7, 2.5)


def test_bare_mcap_file():
    """A single .mcap file (no metadata.yaml) opens; topics rebuilt from the channels."""
    with BagReader(ROSBAG2 / "cdr_test" / "cdr_test_0.mcap") as r:
        assert r.finished and r.metadata is None
        assert r.topics["/array_topic"].count == 4
        assert len(list(r.messages())) == 7


def test_start_ns_and_topic_filter(tmp_path):
    """messages(start_ns=…) drops earlier messages; topics=… filters."""
    written = write_synthetic_bag(tmp_path / "b", 20, samples_per_block=50)
    cut = written[20][1]
    with BagReader(tmp_path / "b") as r:
        got = [(m.topic, m.log_time_ns) for m in r.messages(
            topics=["/rotor/shaft/reference"], start_ns=cut)]
    want = [(t, s) for t, s, _ in written if t == "/rotor/shaft/reference" and s >= cut]
    assert got == want and got


def _killed_bag(tmp_path, n_blocks=300):
    """A bag whose writer 'died': chunks on disk, never closed (no summary, no yaml)."""
    path = tmp_path / "killed"
    w = BagWriter(path, chunk_size=8192, custom_data={"rotorcm.sim_params": "{}"})
    w.add_topic("/v", "std_msgs/msg/String")
    from rotorcm.typestore import serialize, typestore

    cls = typestore().types["std_msgs/msg/String"]
    raws = [serialize(cls(data=f"msg {i:05d} " + "x" * 100), "std_msgs/msg/String")
            for i in range(n_blocks)]
    for i, raw in enumerate(raws):
        w.write("/v", 1000 + i, raw)
    return path, raws  # w deliberately not closed


def test_unfinished_bag_is_recovered(tmp_path, caplog):
    """No footer, no metadata.yaml: complete chunks are read, finished is False."""
    path, raws = _killed_bag(tmp_path)
    assert not (path / "metadata.yaml").exists()
    with caplog.at_level(logging.WARNING, logger="rotorcm.bag"), BagReader(path) as r:
        assert not r.finished
        got = [m.raw for m in r.messages()]
        assert r.custom_data == {"rotorcm.sim_params": "{}"}  # from the first rosbag2 record
    assert "writer did not finish" in caplog.text
    assert 0.9 * len(raws) < len(got) < len(raws)  # all but the open chunk
    assert got == raws[:len(got)]


def test_truncated_file_keeps_complete_chunks(tmp_path):
    """A finished file cut in half yields exactly the chunks before the cut."""
    write_synthetic_bag(tmp_path / "b", 200, samples_per_block=64, chunk_size=16384)
    src = tmp_path / "b" / "b_0.mcap"
    with BagReader(tmp_path / "b") as r:
        full = [m.raw for m in r.messages()]
    data = src.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with BagReader(cut) as r:
        got = [m.raw for m in r.messages()]
        assert not r.finished and any("incomplete record" in p for p in r.problems)
    assert 0 < len(got) < len(full) and got == full[:len(got)]


def test_corrupt_chunk_is_skipped_not_fatal(tmp_path, caplog):
    """Flipped bytes inside one chunk: CRC mismatch, that chunk skipped with a warning."""
    write_synthetic_bag(tmp_path / "b", 200, samples_per_block=64, chunk_size=16384)
    f = tmp_path / "b" / "b_0.mcap"
    with BagReader(tmp_path / "b") as r:
        n_full = len(list(r.messages()))
    data = bytearray(f.read_bytes())
    data[3000:3010] = b"\xff" * 10
    f.write_bytes(bytes(data))
    with caplog.at_level(logging.WARNING, logger="rotorcm.bag"), BagReader(tmp_path / "b") as r:
        n = len(list(r.messages()))
    assert "CRC mismatch" in caplog.text
    assert 0 < n < n_full


@pytest.mark.parametrize(("case", "match"), [
    ("missing", "bag not found"),
    ("no_mcap", "no metadata.yaml and no .mcap"),
    ("empty_file", r"is empty \(0 bytes\)"),
    ("garbage", "not an MCAP file"),
    ("header_only_cut", "truncated or corrupt"),
    ("cut_before_chunk", "nothing to recover"),
    ("listed_missing", "listed in metadata.yaml are missing"),
    ("bad_yaml", "not valid YAML"),
    ("version_99", r"unsupported rosbag2 metadata version 99; supported 1\.\.9"),
    ("version_0", r"unsupported rosbag2 metadata version 0; supported 1\.\.9"),
    ("version_text", "metadata version 'nine' is not an integer"),
])
def test_bad_input_raises_one_line_bag_error(case, match, tmp_path):
    """Each unreadable input raises BagError with a one-line message."""
    bag = tmp_path / "bag"
    if case == "no_mcap":
        bag.mkdir()
        (bag / "notes.txt").write_text("hi")
    elif case == "empty_file":
        bag.mkdir()
        (bag / "bag_0.mcap").write_bytes(b"")
    elif case == "garbage":
        bag.mkdir()
        (bag / "bag_0.mcap").write_bytes(bytes(range(256)) * 10)
    elif case.startswith("version_"):
        write_synthetic_bag(bag, 5)
        meta = bag / "metadata.yaml"
        value = {"version_99": "99", "version_0": "0", "version_text": "nine"}[case]
        meta.write_text(meta.read_text().replace("version: 9", f"version: {value}", 1))
    elif case in ("header_only_cut", "cut_before_chunk", "listed_missing", "bad_yaml"):
        write_synthetic_bag(bag, 5)
        f = bag / "bag_0.mcap"
        data = f.read_bytes()
        if case == "header_only_cut":
            f.write_bytes(data[:20])
        elif case == "cut_before_chunk":
            os.remove(bag / "metadata.yaml")
            f.write_bytes(data[:200])
        elif case == "listed_missing":
            f.rename(bag / "other.mcap")
        else:
            (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    with pytest.raises(BagError, match=match) as info:
        BagReader(bag)
    assert "\n" not in str(info.value)


def test_copy_of_rosbag2_bag_without_metadata(tmp_path):
    """rosbag2's mcap alone (metadata.yaml deleted) still reads; finished is False."""
    shutil.copytree(ROSBAG2 / "convert_a", tmp_path / "c")
    os.remove(tmp_path / "c" / "metadata.yaml")
    with BagReader(tmp_path / "c") as r:
        assert not r.finished  # a directory bag without metadata.yaml
        assert r.message_count == 150


@pytest.mark.parametrize("compression", ["none", "zstd"])
def test_random_damage_never_escapes_as_anything_but_bag_error(compression, tmp_path):
    """Seeded byte flips, cuts and overwrites: reading gives data or BagError, nothing else."""
    import random

    write_synthetic_bag(tmp_path / "src", 30, compression=compression, chunk_size=8192,
                        samples_per_block=64)
    data = (tmp_path / "src" / "src_0.mcap").read_bytes()
    rng = random.Random(5)
    logging.disable(logging.WARNING)
    try:
        for i in range(45):
            d = bytearray(data)
            if i % 3 == 0:
                for _ in range(rng.randint(1, 20)):
                    d[rng.randrange(len(d))] = rng.randrange(256)
            elif i % 3 == 1:
                d = d[:rng.randrange(len(d))]
            else:
                a = rng.randrange(len(d))
                d[a:a + 50] = rng.randbytes(50)
            path = tmp_path / f"f{i}.mcap"
            path.write_bytes(bytes(d))
            try:
                with BagReader(path) as r:
                    list(r.messages())
                    list(r.decoded())
                    _ = (r.custom_data, r.start_ns, r.topics)
            except BagError as exc:
                assert "\n" not in str(exc)
    finally:
        logging.disable(logging.NOTSET)


def test_bag_recorded_with_an_older_definition_decodes_by_its_own(old_report_bag, caplog):
    """FaultHypothesis gained fields (issue 16): a bag written before keeps its own schema
    text, and the reader decodes it with that text (not the current layout over the old
    bytes, which misreads every field after the first hypothesis' evidence)."""
    with caplog.at_level(logging.INFO, logger="rotorcm.bag"), BagReader(old_report_bag) as r:
        decoded = list(r.decoded())
    assert len(decoded) == 2
    msg = decoded[0][2]
    assert [(h.fault_type, round(h.confidence, 3), h.evidence) for h in msg.hypotheses] == \
        [("inner_race_waviness", 0.9, "BPFI"), ("unbalance", 0.4, "1X")]
    assert not hasattr(msg.hypotheses[0], "size_value")  # the fields it was recorded with
    assert (msg.peaks[0].frequency_hz, msg.peaks[0].channel) == (98.5, "disc_x")
    assert msg.header.stamp.sec == 5
    assert "decoded with the bag's own definition" in caplog.text
    assert "rotorcm_msgs/msg/FaultHypothesis" in caplog.text


def test_bag_with_the_current_definition_uses_the_typestore(tmp_path, caplog):
    from rotorcm.messages import FAULT_REPORT_TYPE, make_fault_report
    from rotorcm.typestore import serialize

    msg = make_fault_report(stamp_ns=1, frame_id="f", machine_id="m", bearing="b",
                            window_s=1.0, shaft_hz=25.0, vc_hz=10.0, motion_type="",
                            faults=[{"type": "unbalance", "confidence": 0.8, "size": {
                                "parameter": "eccentricity_m", "value": 3e-5, "low": 2e-5,
                                "high": 4e-5, "unit": "m"}, "misfit": 0.7}], peaks=[])
    with BagWriter(tmp_path / "new") as w:
        w.add_topic("/r", FAULT_REPORT_TYPE)
        w.write("/r", 1, serialize(msg, FAULT_REPORT_TYPE))
    with caplog.at_level(logging.INFO, logger="rotorcm.bag"), BagReader(tmp_path / "new") as r:
        ((_, _, got),) = list(r.decoded())
    h = got.hypotheses[0]
    assert (h.size_parameter, h.size_value, h.misfit) == ("eccentricity_m", 3e-5, 0.7)
    assert "own definition" not in caplog.text
