"""rotorcm.bag.schemas: MCAP schemas from the typestore, installed .msg files or a bag's text."""

from __future__ import annotations

import logging

import pytest

from rotorcm.bag import schemas
from rotorcm.bag.schemas import Schema, ensure_type, register_schema, schema_for
from rotorcm.typestore import msgdef, typestore

SEP = "\n" + "=" * 80 + "\n"


def test_a_known_type_gets_its_text_and_the_installed_hash():
    s = schema_for("rotorcm_msgs/msg/FaultReport")
    assert s.encoding == "ros2msg" and s.data == msgdef("rotorcm_msgs/msg/FaultReport")
    assert "MSG: std_msgs/Header" in s.data and s.type_hash.startswith("RIHS01_")
    installed = schemas.installed_type_hash("rotorcm_msgs/msg/FaultReport")
    assert installed in ("", s.type_hash)  # rclpy's hash when the package is installed


def test_an_unknown_type_gets_an_empty_schema_and_a_warning(caplog):
    with caplog.at_level(logging.WARNING, logger="rotorcm.bag"):
        s = schema_for("h5none_msgs/msg/Missing")
    assert s == Schema("h5none_msgs/msg/Missing", "", "", "")
    assert "no message definition found for h5none_msgs/msg/Missing" in caplog.text
    assert not ensure_type("not_a_message_type")


def test_installed_msg_files_are_loaded_with_their_dependencies(tmp_path, monkeypatch):
    pkg = tmp_path / "share" / "h5demo_msgs" / "msg"
    pkg.mkdir(parents=True)
    (pkg / "Reading.msg").write_text("# a reading\nint32 LIMIT=5\nfloat64[] values_m\n"
                                     "Unit unit\nstd_msgs/Header header\nstring<=8 tag\n")
    (pkg / "Unit.msg").write_text("string name\n")
    monkeypatch.setattr(schemas, "share_dirs", lambda: [tmp_path / "share"])
    assert ensure_type("h5demo_msgs/msg/Reading")
    store = typestore()
    assert {"h5demo_msgs/msg/Reading", "h5demo_msgs/msg/Unit"} <= set(store.fielddefs)
    s = schema_for("h5demo_msgs/msg/Reading")
    assert s.encoding == "ros2msg" and "MSG: h5demo_msgs/Unit" in s.data
    assert not ensure_type("h5demo_msgs/msg/Absent")


def test_a_bags_own_definition_makes_its_type_decodable():
    text = "h5bag_msgs/Inner inner\nint8 n" + SEP + "MSG: h5bag_msgs/Inner\nfloat32 x\n"
    assert register_schema(Schema("h5bag_msgs/msg/Outer", "ros2msg", text, ""))
    assert {"h5bag_msgs/msg/Outer", "h5bag_msgs/msg/Inner"} <= set(typestore().fielddefs)
    assert not register_schema(Schema("h5bag_msgs/msg/Empty", "", "", ""))
    assert not register_schema(Schema("h5bag_msgs/msg/Bad", "ros2msg", "float64 1bad name\n", ""))


@pytest.mark.parametrize(("line", "deps"), [
    ("float64 x", set()), ("uint8[16] raw", set()), ("string<=8 tag", set()),
    ("int32 LIMIT=5", set()), ("Point p", {"geo/msg/Point"}),
    ("std_msgs/Header header", {"std_msgs/msg/Header"}),
    ("geometry_msgs/msg/Pose[] poses", {"geometry_msgs/msg/Pose"}), ("# only a comment", set())])
def test_dependencies_of_a_msg_text(line, deps):
    assert schemas._dependencies(line, "geo") == deps


def test_decoder_for_prefers_the_typestore_unless_the_bag_differs():
    from rotorcm.bag.schemas import decoder_for
    from rotorcm.messages import FAULT_REPORT_TYPE

    decode, note = decoder_for(schema_for(FAULT_REPORT_TYPE))
    assert decode is not None and note == ""
    older = schema_for(FAULT_REPORT_TYPE)._replace(data=schema_for(FAULT_REPORT_TYPE).data
                                                   .replace("string size_note\n", ""))
    decode, note = decoder_for(older)
    assert decode is not None and "rotorcm_msgs/msg/FaultHypothesis" in note
    missing, why = decoder_for(Schema("nobody_msgs/msg/Nothing", "", "", ""))
    assert missing is None and why == "unknown message type 'nobody_msgs/msg/Nothing'"


def test_upgrader_re_encodes_an_older_layout_as_the_current_type(old_report_bag):
    """The pre-issue-16 FaultReport payload becomes a current FaultReport: the recorded
    fields kept, the size fields it lacks NaN / empty; a current bag needs no upgrade; an
    unknown type has no upgrader and says why."""
    import math

    from rotorcm.bag.reader import BagReader
    from rotorcm.bag.schemas import upgrade, upgrader_for
    from rotorcm.messages import FAULT_REPORT_TYPE
    from rotorcm.typestore import deserialize

    with BagReader(old_report_bag) as r:
        convert, note = upgrader_for(r.schema("/analysis/fault_report"))
        raw = next(r.messages()).raw
    assert convert is not None and "re-encoded as the current" in note
    msg = deserialize(convert(raw), FAULT_REPORT_TYPE)
    assert [(h.fault_type, round(h.confidence, 3), h.evidence, h.size_parameter)
            for h in msg.hypotheses] == [("inner_race_waviness", 0.9, "BPFI", ""),
                                         ("unbalance", 0.4, "1X", "")]
    assert all(math.isnan(h.size_value) and math.isnan(h.misfit) for h in msg.hypotheses)
    assert (msg.peaks[0].frequency_hz, msg.peaks[0].channel, msg.header.stamp.sec) == \
        (98.5, "disc_x", 5)
    assert upgrader_for(schema_for(FAULT_REPORT_TYPE)) == (None, "")
    assert upgrader_for(Schema("nobody_msgs/msg/Nothing", "", "", "")) == \
        (None, "unknown message type 'nobody_msgs/msg/Nothing'")
    empty = upgrade(None, "rotorcm_msgs/msg/FaultHypothesis")
    assert empty.fault_type == "" and math.isnan(empty.size_low)
