"""rotorcm view end to end: a WebSocket client (websockets) against the Foxglove server started
in-process, for the live graph (a small in-process publisher) and for a bag.

The client speaks the Foxglove WebSocket protocol as the Foxglove app does: it offers the
``foxglove.websocket.v1`` subprotocol and the ``foxglove.sdk.v1`` name that foxglove-sdk
0.30 servers answer with, reads ``advertise``, sends ``subscribe`` and decodes binary
``MessageData`` frames (opcode 1, uint32 subscription id, uint64 log time, payload).
"""

from __future__ import annotations

import asyncio
import json
import struct
import threading
import time

import numpy as np
import pytest
import websockets

from rotorcm.apps.view.bag_source import BagSource, ReplaySettings
from rotorcm.apps.view.bridge import BridgeSettings, FoxgloveBridge, ViewError
from rotorcm.bag.reader import BagReader
from rotorcm.bag.schemas import schema_for
from rotorcm.bearings import load_preset
from rotorcm.messages import VIBRATION_TYPE, encode_block
from rotorcm.paths import repo_root
from rotorcm.signals import Quantity, VibrationBlock
from rotorcm.typestore import deserialize

SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"]


class Client:
    """Minimal Foxglove WebSocket client: channels by topic, subscriptions, received data."""

    def __init__(self, ws) -> None:
        self.ws = ws
        self.channels: dict[str, dict] = {}
        self.sub_topic: dict[int, str] = {}
        self.data: dict[str, list[tuple[int, bytes]]] = {}
        self.retries = 0

    async def pump(self, until, timeout_s: float) -> bool:
        """Handle frames until ``until()`` is true or ``timeout_s`` passed."""
        deadline = time.monotonic() + timeout_s
        while not until():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            try:
                frame = await asyncio.wait_for(self.ws.recv(), min(left, 0.2))
            except TimeoutError:
                continue
            if isinstance(frame, bytes):
                if frame[0] == 1:  # MessageData (opcode 2 = Time, 9 bytes)
                    _op, sub, t_ns = struct.unpack_from("<BIQ", frame)
                    self.data.setdefault(self.sub_topic[sub], []).append((t_ns, frame[13:]))
            else:
                msg = json.loads(frame)
                if msg.get("op") == "advertise":
                    self.channels.update({c["topic"]: c for c in msg["channels"]})
                elif msg.get("op") == "status" and "Unknown channel ID" in msg["message"]:
                    await self._resubscribe(int(msg["message"].rsplit(":", 1)[1]))
        return True

    async def _resubscribe(self, channel_id: int) -> None:
        """foxglove-sdk 0.30.3 may refuse a subscription sent right after the channel's
        advertisement ("Unknown channel ID"); send it again, as a client must."""
        self.retries += 1
        await asyncio.sleep(0.1)
        subs = [{"id": sid, "channelId": channel_id} for sid, topic in self.sub_topic.items()
                if self.channels[topic]["id"] == channel_id]
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    async def subscribe(self, topics) -> None:
        subs = []
        for topic in topics:
            sid = len(self.sub_topic) + 1
            self.sub_topic[sid] = topic
            subs.append({"id": sid, "channelId": self.channels[topic]["id"]})
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def json_records(self, topic: str) -> list[dict]:
        return [json.loads(p) for _, p in self.data.get(topic, [])]


def _connect(bridge: FoxgloveBridge):
    return websockets.connect(f"ws://127.0.0.1:{bridge.port}", subprotocols=SUBPROTOCOLS,
                              proxy=None, open_timeout=10, close_timeout=0.3)


def _blocks(n: int, topic_rate_hz: float = 4000.0) -> list[bytes]:
    rng = np.random.default_rng(7)
    out = []
    for i in range(n):
        out.append(encode_block(VibrationBlock(
            stamp_ns=10**18 + i * 50_000_000, frame_id="disc", quantity=Quantity.DISPLACEMENT,
            unit="m", sample_rate_hz=topic_rate_hz, first_sample_index=200 * i,
            channel_names=("disc_x", "disc_y"), samples=rng.normal(size=(2, 200)) * 1e-6)))
    return out


def test_live_graph_channels_and_cdr_payloads(ros_graph):
    """A sensor-QoS (best effort) publisher in a namespace: the server advertises its topic with
    the ros2msg schema and cdr encoding plus the derived /samples channel; the payloads a
    subscribed client receives are the published CDR bytes, and the derived records hold
    the channels at <= max_sample_rate_hz."""
    from rclpy.qos import qos_profile_sensor_data
    from rotorcm_msgs.msg import VibrationChunk

    from rotorcm.apps.view.ros_source import GraphSource

    topic = "/m1/vibration/displacement"
    raws = _blocks(40)
    with FoxgloveBridge(BridgeSettings(port=0, max_sample_rate_hz=400.0)) as bridge:
        pub = ros_graph.node("talker").create_publisher(VibrationChunk, topic,
                                                        qos_profile_sensor_data)
        source = ros_graph.add(GraphSource(bridge, discovery_period_s=0.1,
                                           context=ros_graph.context))

        async def session() -> Client:
            async with _connect(bridge) as ws:
                assert ws.subprotocol in SUBPROTOCOLS
                c = Client(ws)
                assert await c.pump(lambda: {topic, f"{topic}/samples"} <= set(c.channels), 20)
                await c.subscribe([topic, f"{topic}/samples"])
                assert await c.pump(lambda: bridge.listener.subscriptions >= 2, 5)
                for raw in raws:  # publish while reading: the graph thread bridges them
                    pub.publish(raw)
                    await c.pump(lambda: False, 0.02)
                await c.pump(lambda: len(c.data.get(topic, [])) >= len(raws) // 2, 5)
                return c

        client = asyncio.run(session())
        assert source.counts[topic] > 0
    ch = client.channels[topic]
    assert (ch["encoding"], ch["schemaName"], ch["schemaEncoding"]) == (
        "cdr", VIBRATION_TYPE, "ros2msg")
    assert ch["schema"] == schema_for(VIBRATION_TYPE).data
    got = [p for _, p in client.data[topic]]
    assert len(got) >= len(raws) // 2  # best effort may drop a few, not most
    assert all(p in raws for p in got)  # byte-for-byte the published CDR
    assert got == [r for r in raws if r in got]  # in publishing order
    records = client.json_records(f"{topic}/samples")
    assert records and set(records[0]) == {"disc_x", "disc_y"}
    assert all(abs(r["disc_x"]) < 1e-5 for r in records)


def test_bag_served_as_recorded_and_analysed_on_the_way():
    """A shipped sensor-only bag: every topic advertised with the bag's own schema; each
    subscribed payload equals the bag's CDR bytes, in order, with the bag's log times; the
    analysis on the way publishes the spectrum as XY with the bearing's VC stem and the
    diagnosis as text."""
    bag = repo_root() / "bags" / "unbalance"
    with BagReader(bag) as reader:
        want = {t: [(m.log_time_ns, m.raw) for m in reader.messages([t])]
                for t in reader.topics}
        schemas = {t: reader.schema(t).data for t in reader.topics}
    with FoxgloveBridge(BridgeSettings(port=0)) as bridge:
        source = BagSource(bag, bridge, ReplaySettings(rate=0.0, window_s=2.0, hop_s=1.0))
        assert source.analysed_topic == "/vibration/displacement"
        topics = [*want, "/analysis/spectrum/xy", "/analysis/fault_report/text",
                  "/analysis/poincare/xy", "/diagnostics"]

        async def session() -> tuple[Client, object]:
            async with _connect(bridge) as ws:
                c = Client(ws)
                assert await c.pump(lambda: set(topics) <= set(c.channels), 10)
                await c.subscribe(topics)
                assert await c.pump(lambda: bridge.listener.subscriptions >= len(topics), 5)
                stats = await asyncio.to_thread(source.play)
                await c.pump(lambda: all(len(c.data.get(t, [])) == len(v)
                                         for t, v in want.items()), 10)
                await c.pump(lambda: False, 0.3)  # the derived records of the last window
                return c, stats

        client, stats = asyncio.run(session())
        source.close()
    assert stats.messages == sum(map(len, want.values())) and stats.analysed_windows >= 2
    for t, msgs in want.items():
        assert client.channels[t]["schema"] == schemas[t]
        assert client.data[t] == msgs  # payloads and log times exactly the bag's
    spectra = client.json_records("/analysis/spectrum/xy")
    assert spectra, "no XY spectrum derived from the analysis"
    vc = load_preset("jis6306").frequencies(25.0).vc_hz
    s = spectra[-1]
    assert abs(s["line_frequencies_hz"]["vc"] - vc) < 0.5
    stem = np.array(s["lines"]["vc"])
    freq = np.array(s["frequency_hz"])
    assert abs(freq[np.argmax(stem)] - vc) <= freq[1] - freq[0]
    texts = client.json_records("/analysis/fault_report/text")
    assert texts and texts[-1]["top_fault"] == "unbalance"
    assert "unbalance" in texts[-1]["text"]
    section = client.json_records("/analysis/poincare/xy")[-1]
    assert len(section["x"]) == len(section["y"]) > 10
    diag = [deserialize(p, "diagnostic_msgs/msg/DiagnosticArray").status[0]
            for _, p in client.data["/diagnostics"]]
    assert len(diag) == stats.analysed_windows
    assert "unbalance" in diag[-1].message and diag[-1].level in (1, 2)  # WARN or ERROR
    assert diag[-1].name.endswith("bearing jis6306") and client.channels["/diagnostics"][
        "schemaName"] == "diagnostic_msgs/msg/DiagnosticArray"


def test_port_in_use_is_a_clear_error():
    """A second server on the same port: ViewError naming the address, not a traceback."""
    with FoxgloveBridge(BridgeSettings(port=0)) as first:
        with pytest.raises(ViewError, match=f"127.0.0.1:{first.port}"):
            FoxgloveBridge(BridgeSettings(port=first.port))


def test_topic_without_definition_is_not_advertised(caplog):
    with FoxgloveBridge(BridgeSettings(port=0)) as bridge:
        assert not bridge.add_topic("/x", "unknown_pkg/msg/Thing", "")
        assert "/x" not in bridge.topics
        bridge.publish("/x", b"\x00\x01", 1)  # ignored, no error
    assert "no message definition" in caplog.text


def test_malformed_payload_forwarded_raw_and_derived_skipped(caplog):
    """A payload that does not decode: the raw channel still gets it, its derived record is
    skipped and counted; the next good message is derived again."""
    with FoxgloveBridge(BridgeSettings(port=0)) as bridge:
        topic = "/vibration/displacement"
        bridge.add_topic(topic, VIBRATION_TYPE, schema_for(VIBRATION_TYPE).data)
        done = threading.Event()

        async def session() -> Client:
            async with _connect(bridge) as ws:
                c = Client(ws)
                await c.pump(lambda: f"{topic}/samples" in c.channels, 10)
                await c.subscribe([topic, f"{topic}/samples"])
                await c.pump(lambda: bridge.listener.subscriptions >= 2, 5)
                bridge.publish(topic, b"\x00\x01\x00\x00garbage", 5)
                bridge.publish(topic, _blocks(1)[0], 6)
                await c.pump(lambda: len(c.data.get(topic, [])) == 2
                             and len(c.data.get(f"{topic}/samples", [])) == 5, 5)
                done.set()
                return c

        client = asyncio.run(session())
    assert done.is_set()
    assert [t for t, _ in client.data[topic]] == [5, 6]
    assert len(client.json_records(f"{topic}/samples")) == 200 // 40  # 4 kHz -> 500 Hz
    assert bridge.skipped == {topic: 1}
    assert caplog.text.count("cannot derive plot records") == 1


def test_bag_of_an_older_definition_is_served_as_the_current_type(old_report_bag, caplog):
    """A FaultReport bag recorded before the size fields (issue 16): served re-encoded as the
    current type, so the bridge's own text record decodes it (no skipped message; the old
    bytes under the current layout would not) and a client decoding with the served schema
    reads the recorded hypotheses."""
    import logging

    from rotorcm.messages import FAULT_REPORT_TYPE

    caplog.set_level(logging.INFO, logger="rotorcm.view")
    sent: list[bytes] = []
    with FoxgloveBridge(BridgeSettings(port=0)) as bridge:
        publish = bridge.publish
        bridge.publish = lambda t, raw, ns: (  # type: ignore[method-assign]
            sent.append(raw), publish(t, raw, ns))
        source = BagSource(old_report_bag, bridge, ReplaySettings(rate=0.0, analyze=False))
        assert source.served == ["/analysis/fault_report"]
        assert source.play().messages == 2
        source.close()
        assert bridge.skipped == {}
    msg = deserialize(sent[0], FAULT_REPORT_TYPE)
    assert [(h.fault_type, h.evidence) for h in msg.hypotheses] == \
        [("inner_race_waviness", "BPFI"), ("unbalance", "1X")]
    assert "re-encoded as the current" in caplog.text
