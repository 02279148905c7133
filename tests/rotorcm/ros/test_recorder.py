"""Recorder node in an in-process graph: raw bytes, real QoS offers, stamps, discovery,
rosbag2's reliability rule, sim time, dropped-sample accounting."""

from __future__ import annotations

import time

from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from rotorcm.bag.qos import Reliability
from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import vibration_stream
from rotorcm.messages import VIBRATION_TYPE
from rotorcm.ros.bagtools import from_rclpy
from rotorcm.ros.recorder import Recorder
from rotorcm.ros.testing import wait_for

TOPIC = "/rotor/vibration/displacement"
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


def _vib_publisher(graph, name, qos, topic=TOPIC):
    from rotorcm_msgs.msg import VibrationChunk

    node = graph.node(name)
    return node, node.create_publisher(VibrationChunk, topic, qos)


def _recorder(graph, path, **kwargs):
    return graph.add(Recorder(path, context=graph.context, **kwargs))


def test_records_raw_bytes_offers_hash_and_stamps(ros_graph, tmp_path):
    """Payloads unchanged; offers and type hash as the graph reports; log ≥ publish time."""
    node, pub = _vib_publisher(ros_graph, "src", RELIABLE)
    rec = _recorder(ros_graph, tmp_path / "bag", topics=[TOPIC])
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    raws = [v for _, v, _ in vibration_stream(20, samples_per_block=128)]
    t_before = time.time_ns()
    for raw in raws:
        pub.publish(raw)
    assert wait_for(lambda: rec.message_count == len(raws), 10.0)
    t_after = time.time_ns()
    (endpoint,) = node.get_publishers_info_by_topic(TOPIC)
    rec.stop()
    with BagReader(tmp_path / "bag") as r:
        msgs = list(r.messages())
        info = r.topics[TOPIC]
    assert [m.raw for m in msgs] == raws
    assert info.msgtype == VIBRATION_TYPE
    assert info.type_hash == str(endpoint.topic_type_hash)
    assert info.offered_qos == (from_rclpy(endpoint.qos_profile),)
    assert info.offered_qos[0].reliability is Reliability.RELIABLE
    for m in msgs:
        assert t_before <= m.publish_time_ns <= m.log_time_ns <= t_after
    assert rec.drops.dropped == {TOPIC: 0}


def test_best_effort_when_any_publisher_is_best_effort(ros_graph, tmp_path):
    """One reliable + one best-effort publisher → best-effort subscription, both offers."""
    _, _pub_r = _vib_publisher(ros_graph, "rel", RELIABLE)
    _, _pub_b = _vib_publisher(ros_graph, "be", qos_profile_sensor_data)
    src = ros_graph.node("probe")
    assert wait_for(lambda: len(src.get_publishers_info_by_topic(TOPIC)) == 2, 10.0)
    rec = _recorder(ros_graph, tmp_path / "bag", topics=[TOPIC])
    assert TOPIC in rec._subs
    assert rec._subs[TOPIC].qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    rec.stop()
    with BagReader(tmp_path / "bag") as r:
        offers = r.topics[TOPIC].offered_qos
    assert sorted(o.reliability for o in offers) == [Reliability.RELIABLE,
                                                      Reliability.BEST_EFFORT]


def test_all_discovers_late_topics_and_skips_noise_if_asked(ros_graph, tmp_path):
    """--all picks up a topic advertised later; skip_noise drops /rosout, /parameter_events."""
    rec = _recorder(ros_graph, tmp_path / "bag", all_topics=True, skip_noise=True,
                    discovery_period_s=0.05)
    _node, pub = _vib_publisher(ros_graph, "late", RELIABLE, topic="/late/vibration")
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    raw = next(vibration_stream(1))[1]
    pub.publish(raw)
    assert wait_for(lambda: rec.counts.get("/late/vibration") == 1, 10.0)
    rec.stop()
    with BagReader(tmp_path / "bag") as r:
        assert "/late/vibration" in r.topics
        assert not {"/rosout", "/parameter_events"} & set(r.topics)


def test_dropped_samples_counted_per_topic(ros_graph, tmp_path):
    """A missing chunk shows up as its samples in the drop count (first_sample_index gap)."""
    _, pub = _vib_publisher(ros_graph, "src", RELIABLE)
    rec = _recorder(ros_graph, tmp_path / "bag", topics=[TOPIC])
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    raws = [v for _, v, _ in vibration_stream(10, samples_per_block=100)]
    sent = [r for i, r in enumerate(raws) if i not in (3, 7)]  # lose two chunks
    for raw in sent:
        pub.publish(raw)
    assert wait_for(lambda: rec.message_count == len(sent), 10.0)
    rec.stop()
    assert rec.drops.dropped == {TOPIC: 200}
    assert rec.drops.streams[TOPIC].gaps == 2


def test_use_sim_time_log_time_follows_clock(ros_graph, tmp_path):
    """With use_sim_time the log time is node.now() driven by /clock."""
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from rotorcm.ros.qos import CLOCK_QOS

    clock_node = ros_graph.node("clock")
    clock_pub = clock_node.create_publisher(Clock, "/clock", CLOCK_QOS)
    _, pub = _vib_publisher(ros_graph, "src", RELIABLE)
    rec = _recorder(ros_graph, tmp_path / "bag", topics=[TOPIC],
                    parameter_overrides=[Parameter("use_sim_time", value=True)])
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)

    def clock_is_set():
        msg = Clock()
        msg.clock.sec = 42
        clock_pub.publish(msg)
        return rec.get_clock().now().nanoseconds == 42_000_000_000

    assert wait_for(clock_is_set, 10.0)
    pub.publish(next(vibration_stream(1))[1])
    assert wait_for(lambda: rec.message_count == 1, 10.0)
    rec.stop()
    with BagReader(tmp_path / "bag") as r:
        (m,) = list(r.messages())
    assert m.log_time_ns == 42_000_000_000
    assert m.publish_time_ns > 1e18  # the source stamp stays wall time


def test_record_cli_namespace_from_ros_args(ros_graph, tmp_path, capsys):
    """``rotorcm record vib -o BAG --ros-args -r __ns:=/m1`` records /m1/vib (relative name)."""
    import threading

    from rotorcm.apps.cli.main import main

    _, pub = _vib_publisher(ros_graph, "src", RELIABLE, topic="/m1/vib")
    raw = next(vibration_stream(1))[1]
    stop = threading.Event()

    def feed():
        while not stop.wait(0.02):
            pub.publish(raw)

    thread = threading.Thread(target=feed)
    thread.start()
    try:
        rc = main(["record", "vib", "-o", str(tmp_path / "ns"), "--duration", "5",
                   "--domain-id", str(ros_graph.domain_id), "--ros-args", "-r", "__ns:=/m1"])
    finally:
        stop.set()
        thread.join()
    assert rc == 0
    assert "/m1/vib:" in capsys.readouterr().out
    with BagReader(tmp_path / "ns") as r:
        assert set(r.topics) == {"/m1/vib"} and r.topics["/m1/vib"].count > 0


def test_default_flush_puts_received_messages_on_disk_within_a_fraction_of_a_second(
        ros_graph, tmp_path):
    """What a SIGKILL can lose is bounded by the flush period: with the defaults, messages
    are readable from the still-open bag 0.4 s after they were received (the old 1 s
    default held small messages in memory for up to a second)."""
    _node, pub = _vib_publisher(ros_graph, "src", RELIABLE)
    rec = _recorder(ros_graph, tmp_path / "bag", topics=[TOPIC])
    try:
        assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
        time.sleep(0.3)  # off the timer's first tick
        for _round in range(3):
            raws = [v for _, v, _ in vibration_stream(5, samples_per_block=64)]
            n_before = rec.message_count
            for raw in raws:
                pub.publish(raw)
            want = n_before + len(raws)
            assert wait_for(lambda w=want: rec.message_count == w, 10.0)
            time.sleep(0.4)
            with BagReader(tmp_path / "bag") as r:  # the bag as a SIGKILL would leave it
                assert not r.finished
                assert sum(1 for _ in r.messages()) == rec.message_count
    finally:
        rec.stop()


def test_discovered_topic_says_why_a_topic_cannot_be_used_or_is_not_ready():
    """rotorcm.ros.bagtools.discovered_topic, shared by the recorder and the live view."""
    from rotorcm.ros.bagtools import discovered_topic

    class _Graph:
        def __init__(self, infos):
            self.infos = infos

        def get_publishers_info_by_topic(self, name):
            return self.infos

    why = discovered_topic(_Graph(["p"]), "/t", ["std_msgs/msg/String", "std_msgs/msg/Int32"])
    assert isinstance(why, str) and "more than one type" in why
    why = discovered_topic(_Graph(["p"]), "/t", ["no_such_pkg/msg/Thing"])
    assert isinstance(why, str) and "not installed" in why
    assert discovered_topic(_Graph([]), "/t", ["std_msgs/msg/String"]) is None
    msgtype, cls, infos = discovered_topic(_Graph(["p"]), "/t", ["std_msgs/msg/String"])
    assert msgtype == "std_msgs/msg/String" and cls.__name__ == "String" and infos == ["p"]
