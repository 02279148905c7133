"""Player node in an in-process graph: round trip into the recorder, QoS from recorded
offers, remap/topics/start offset, timing, /clock, loop, rosbag2-written bags."""

from __future__ import annotations

import threading

import pytest
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import RELIABLE_OFFER, SENSOR_OFFER, write_synthetic_bag
from rotorcm.errors import BagError
from rotorcm.paths import shared_dir
from rotorcm.ros.player import Player, parse_remaps
from rotorcm.ros.recorder import Recorder
from rotorcm.ros.testing import wait_for

ROSBAG2 = shared_dir() / "data" / "rosbag2"
VIB = "/rotor/vibration/displacement"
SHAFT = "/rotor/shaft/reference"


def _player(graph, bag, **kwargs):
    return graph.add(Player(bag, context=graph.context, **kwargs))


def _counter(graph, topic, qos=qos_profile_sensor_data, name="sink"):
    from rotorcm_msgs.msg import VibrationChunk

    got: list[bytes] = []
    node = graph.node(name)
    node.create_subscription(VibrationChunk, topic, lambda raw: got.append(raw), qos, raw=True)
    return got


def test_simulated_bag_play_record_round_trip(ros_graph, tmp_path):
    """simulate → play → record: payload bytes, counts and order of the copy equal the source.

    The source bag is written by BagWriter with rotorcm.messages payloads (what
    ``rotorcm simulate --out`` writes); reliable offers, so the copy must be exact.
    """
    src = tmp_path / "src"
    written = write_synthetic_bag(src, 120, offers=(RELIABLE_OFFER,), samples_per_block=200)
    rec = ros_graph.add(Recorder(tmp_path / "copy", topics=[VIB, SHAFT],
                                 context=ros_graph.context))
    player = _player(ros_graph, src, rate=4.0)
    assert player.wait_for_subscribers(10.0)
    stats = player.play()
    assert stats.published == {VIB: 120, SHAFT: 120}
    assert wait_for(lambda: rec.message_count == len(written), 10.0)
    rec.stop()
    with BagReader(tmp_path / "copy") as r:
        copy = [(m.topic, m.raw) for m in r.messages()]
        assert {n: t.count for n, t in r.topics.items()} == {VIB: 120, SHAFT: 120}
    assert copy == [(t, raw) for t, _, raw in written]
    assert rec.drops.dropped == {VIB: 0}


def test_qos_taken_from_recorded_offers(ros_graph, tmp_path):
    """Best-effort offers → best-effort publisher; no offers → reliable (Rosbag2QoS{})."""
    write_synthetic_bag(tmp_path / "be", 3, offers=(SENSOR_OFFER,))
    write_synthetic_bag(tmp_path / "none", 3, offers=())
    be = _player(ros_graph, tmp_path / "be")
    none = _player(ros_graph, tmp_path / "none", node_name="p2")
    assert be.topic_publishers[VIB].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert none.topic_publishers[VIB].qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert be.topic_publishers[VIB].qos_profile.depth == 10  # default history


def test_remap_topics_and_start_offset(ros_graph, tmp_path):
    """Only --topics are played, under the remapped name, from the start offset on."""
    written = write_synthetic_bag(tmp_path / "b", 40, samples_per_block=250,  # 25 ms blocks
                                  offers=(RELIABLE_OFFER,))
    got = _counter(ros_graph, "/other/vib",
                   QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
    player = _player(ros_graph, tmp_path / "b", topics=[VIB], remap=parse_remaps(
        [f"{VIB}:=/other/vib"]), start_offset_s=0.5, as_fast_as_possible=True)
    assert set(player.topic_publishers) == {VIB}
    assert player.wait_for_subscribers(10.0)
    stats = player.play()
    t0 = written[0][1]
    want = [raw for t, s, raw in written if t == VIB and s >= t0 + 500_000_000]
    assert stats.published == {"/other/vib": len(want)} and len(want) == 20
    assert wait_for(lambda: len(got) == len(want), 5.0)
    assert got == want


def test_rate_scales_recorded_timing(ros_graph, tmp_path):
    """At rate 4 a 1 s bag takes at least 0.25 s; as fast as possible ignores 5 s gaps."""
    write_synthetic_bag(tmp_path / "one", 11, samples_per_block=1000)  # 0.1 s blocks
    stats = _player(ros_graph, tmp_path / "one", rate=4.0).play()
    assert stats.elapsed_s >= 1.0 / 4.0 * 0.98
    write_synthetic_bag(tmp_path / "slow", 4, samples_per_block=50_000)  # 5 s blocks
    fast = _player(ros_graph, tmp_path / "slow", as_fast_as_possible=True, node_name="p2")
    assert fast.play().elapsed_s < 5.0


def test_clock_drives_sim_time_node(ros_graph, tmp_path):
    """--clock: a use_sim_time node's now() lies inside the bag's time range."""
    write_synthetic_bag(tmp_path / "b", 20, samples_per_block=250, start_ns=7_000_000_000)
    sim = ros_graph.node("simnode", parameter_overrides=[Parameter("use_sim_time", value=True)])
    seen: list[int] = []
    sim.create_timer(0.01, lambda: seen.append(sim.get_clock().now().nanoseconds))
    player = _player(ros_graph, tmp_path / "b", clock_hz=100.0)
    stats = player.play()
    assert stats.clock_messages > 5
    assert wait_for(lambda: any(t > 0 for t in seen), 5.0)
    stamps = [t for t in seen if t > 0]
    assert 7_000_000_000 <= min(stamps) and max(stamps) <= 7_000_000_000 + 500_000_000


def test_loop_until_stopped(ros_graph, tmp_path):
    """--loop replays the bag again until stop()."""
    write_synthetic_bag(tmp_path / "b", 5)
    player = _player(ros_graph, tmp_path / "b", loop=True, as_fast_as_possible=True)
    result = {}
    thread = threading.Thread(target=lambda: result.update(s=player.play()))
    thread.start()
    assert wait_for(lambda: player.stats.loops >= 3, 10.0)
    player.stop()
    thread.join(5.0)
    assert not thread.is_alive() and result["s"].published[VIB] >= 15


def test_rosbag2_v8_bag_plays_known_types_and_skips_unknown(ros_graph):
    """rosbag2's v8 bag: test_msgs topics play with their offers; rosbag2_interfaces skipped."""
    player = _player(ros_graph, ROSBAG2 / "bag_with_topics_and_service_events")
    assert "/events/write_split" in player.stats.skipped_topics  # not installed
    pub = player.topic_publishers["/test_topic1"]
    assert pub.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert pub.qos_profile.durability == DurabilityPolicy.VOLATILE
    from test_msgs.msg import Strings

    got = []
    node = ros_graph.node("sink")
    node.create_subscription(Strings, "/test_topic1", got.append,
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    assert player.wait_for_subscribers(0.5) is False  # other topics have no subscriber
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    stats = player.play()
    assert stats.published["/test_topic1"] == 1
    assert wait_for(lambda: len(got) == 1, 5.0)
    assert got[0].string_value_default1 == "Hello world!"


def test_recorded_clock_is_never_replayed(ros_graph, tmp_path):
    """A bag containing /clock: that topic is skipped (the player owns /clock)."""
    from rotorcm.bag import BagWriter
    from rotorcm.typestore import serialize, typestore

    cls = typestore().types["rosgraph_msgs/msg/Clock"]
    time_cls = typestore().types["builtin_interfaces/msg/Time"]
    with BagWriter(tmp_path / "c") as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        w.add_topic("/s", "std_msgs/msg/String")
        w.write("/clock", 5, serialize(cls(clock=time_cls(sec=1, nanosec=0)),
                                       "rosgraph_msgs/msg/Clock"))
        w.write("/s", 6, serialize(typestore().types["std_msgs/msg/String"](data="x"),
                                   "std_msgs/msg/String"))
    player = _player(ros_graph, tmp_path / "c", clock_hz=10.0)
    assert "/clock" in player.stats.skipped_topics
    assert player.play().published == {"/s": 1}


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"rate": 0.0}, "invalid rate"), ({"start_offset_s": -1.0}, "start offset"),
    ({"topics": ["/nope"]}, "not in bag"), ({"clock_hz": -1.0}, "clock rate"),
])
def test_player_option_errors(ros_graph, tmp_path, kwargs, match):
    """Bad options raise BagError naming the option."""
    write_synthetic_bag(tmp_path / "b", 2)
    with pytest.raises(BagError, match=match):
        Player(tmp_path / "b", context=ros_graph.context, **kwargs)
    with pytest.raises(BagError, match="OLD:=NEW"):
        parse_remaps(["nope"])


def test_bag_of_an_older_definition_plays_as_the_installed_type(ros_graph, old_report_bag):
    """A FaultReport bag recorded before FaultHypothesis gained the size fields (issue 16)
    reaches a subscriber of the installed type with its recorded values (the old bytes
    under the new type would not parse), the size fields NaN / empty."""
    import math

    from rotorcm_msgs.msg import FaultReport

    got: list = []
    ros_graph.node("report_sink").create_subscription(
        FaultReport, "/analysis/fault_report", got.append, 10)
    player = _player(ros_graph, old_report_bag, as_fast_as_possible=True)
    assert player.wait_for_subscribers(10.0)
    assert player.play().published == {"/analysis/fault_report": 2}
    assert wait_for(lambda: len(got) == 2, 10.0)
    h = got[0].hypotheses
    assert [(x.fault_type, x.evidence) for x in h] == [("inner_race_waviness", "BPFI"),
                                                       ("unbalance", "1X")]
    assert h[0].size_parameter == "" and math.isnan(h[0].size_value)
    assert got[0].peaks[0].channel == "disc_x" and got[0].header.stamp.sec == 5
