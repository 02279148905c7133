"""rotorcm.bag.metadata: rosbag2 metadata.yaml round trips, yaml-cpp layout, refused versions."""

from __future__ import annotations

import pytest
import yaml

from rotorcm.bag.metadata import (
    METADATA_VERSION,
    TIME_MAX_NS,
    BagMetadata,
    FileEntry,
    TopicEntry,
    emit_yaml,
    read_metadata_file,
)
from rotorcm.bag.qos import QosProfile
from rotorcm.errors import BagError


def _meta() -> BagMetadata:
    topic = TopicEntry("/vibration/displacement", "rotorcm_msgs/msg/VibrationChunk",
                       offered_qos=(QosProfile(),), type_hash="RIHS01_ab", message_count=3)
    return BagMetadata(duration_ns=2_000_000_000, starting_time_ns=10**18, message_count=3,
                       topics=[topic], relative_file_paths=["b_0.mcap"],
                       files=[FileEntry("b_0.mcap", 10**18, 2_000_000_000, 3)],
                       custom_data={"rotorcm.sim_params": '{"a": 1}'})


def test_file_text_round_trips_through_any_yaml_reader():
    m = _meta()
    node = yaml.safe_load(m.file_text())
    assert node["rosbag2_bagfile_information"]["version"] == METADATA_VERSION
    back = BagMetadata.from_node(node)
    assert back == m
    assert BagMetadata.from_node(yaml.safe_load(m.serialized())) == m  # no top-level key


def test_the_layout_is_yaml_cpp_block_style():
    """Empty containers, quoting of what YAML would read as another type (yes -> bool)."""
    text = emit_yaml({"k": [], "e": {}, "s": "", "n": None, "t": True, "q": "a: b",
                      "l": [{"x": 1}, "y"], "yes": "yes"})
    assert text.splitlines() == ['k:', '  []', 'e: ~', 's: ""', 'n: ~', 't: true',
                                 'q: "a: b"', 'l:', '  - x: 1', '  - y', '"yes": "yes"']
    assert not text.endswith("\n")


def test_an_empty_bag_starts_at_time_max_and_has_no_custom_data():
    node = BagMetadata().to_node()
    assert node["starting_time"]["nanoseconds_since_epoch"] == TIME_MAX_NS
    assert node["custom_data"] is None and node["topics_with_message_count"] == []


def test_older_versions_read_and_newer_ones_are_refused():
    node = _meta().to_node()
    node["version"] = 3  # before QoS offers were stored
    old = BagMetadata.from_node(node)
    assert old.version == 3 and old.topics[0].offered_qos == ()
    for bad, why in ((10, "unsupported rosbag2 metadata version 10"), (0, "version 0"),
                     ("nine", "is not an integer"), (True, "is not an integer")):
        node["version"] = bad
        with pytest.raises(BagError, match=why):
            BagMetadata.from_node(node, source="b/metadata.yaml")


@pytest.mark.parametrize(("node", "why"), [
    ([1, 2], "not a rosbag2 metadata mapping"),
    ({"version": 9, "duration": {}}, "malformed rosbag2 metadata"),
    ({"version": 9, "duration": {"nanoseconds": 0},
      "starting_time": {"nanoseconds_since_epoch": 0}, "custom_data": ["x"]},
     "custom_data must be a map"),
])
def test_malformed_metadata_names_the_source(node, why):
    with pytest.raises(BagError, match=f"^src: {why}"):
        BagMetadata.from_node(node, source="src")


def test_reading_a_file(tmp_path):
    p = tmp_path / "metadata.yaml"
    p.write_text(_meta().file_text(), encoding="utf-8")
    assert read_metadata_file(p) == _meta()
    p.write_text("a: [unclosed", encoding="utf-8")
    with pytest.raises(BagError, match="is not valid YAML"):
        read_metadata_file(p)
    with pytest.raises(BagError, match="cannot read"):
        read_metadata_file(tmp_path / "missing.yaml")
