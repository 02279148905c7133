"""Player node: rosbag2 MCAP bag → ROS 2 topics, raw CDR bytes with recorded timing.

Thin shell over :class:`rotorcm.bag.reader.BagReader`, following rosbag2's player
(ros-conventions §1, §2): each topic is published with the QoS adapted from its
recorded offers (:func:`rotorcm.bag.qos.adapt_offer_to_recorded_offers`: reliability,
durability etc. from the offers, default history; no offers → reliable); message
spacing is the recorded log-time spacing divided by ``rate`` (or none with
``as_fast_as_possible``); ``clock_hz > 0`` publishes ``/clock``
(``rosgraph_msgs/Clock``, best effort) with the playback time, and a recorded
``/clock`` is never replayed. Types without an installed message class are skipped
with a warning. A topic the bag defines otherwise than the installed type (recorded before
a message gained fields, e.g. a ``FaultReport`` from before issue 16) is decoded with the
bag's own definition and re-encoded as the installed type
(:func:`rotorcm.bag.schemas.upgrader_for`): subscribers never get the old layout under
the new type. :meth:`Player.play` runs in the caller's thread; the node itself needs
no spinning.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from rclpy.node import Node

from rotorcm.bag.qos import adapt_offer_to_recorded_offers
from rotorcm.bag.reader import BagReader
from rotorcm.bag.schemas import upgrader_for
from rotorcm.errors import BagError
from rotorcm.ros.bagtools import message_class, to_rclpy
from rotorcm.ros.qos import CLOCK_QOS

__all__ = ["CLOCK_TOPIC", "PlayStats", "Player", "parse_remaps"]

CLOCK_TOPIC = "/clock"


def parse_remaps(items: Iterable[str]) -> dict[str, str]:
    """``["OLD:=NEW", ...]`` → ``{OLD: NEW}``; raises BagError on a malformed item.

    Raises
    ------
    BagError
        An item is not of the form ``OLD:=NEW``.
    """
    out = {}
    for item in items:
        old, sep, new = item.partition(":=")
        if not sep or not old or not new:
            msg = f"invalid remap {item!r}: expected OLD:=NEW"
            raise BagError(msg)
        out[old] = new
    return out


@dataclass
class PlayStats:
    """What one :meth:`Player.play` call did."""

    published: dict[str, int] = field(default_factory=dict)  #: per output topic
    skipped_topics: dict[str, str] = field(default_factory=dict)  #: topic → reason
    loops: int = 0
    clock_messages: int = 0
    elapsed_s: float = 0.0

    @property
    def message_count(self) -> int:
        """Messages published (all topics)."""
        return sum(self.published.values())


class Player(Node):
    """Replay a bag.

    Parameters
    ----------
    bag : str or PathLike
        Bag directory or ``.mcap`` file.
    rate : float
        Playback speed factor (> 0); 2 plays twice as fast.
    as_fast_as_possible : bool
        Ignore the recorded timing.
    clock_hz : float
        Publish ``/clock`` at this rate of wall time (Hz); 0 = no clock.
    loop : bool
        Start over at the end (until :meth:`stop`).
    topics : iterable of str, optional
        Only these recorded topics.
    remap : mapping of str to str
        Recorded topic → published topic.
    start_offset_s : float
        Skip the first seconds of the bag (s).
    **node_kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ...).

    Raises
    ------
    BagError
        Unreadable bag, bad option, or nothing playable.
    """

    def __init__(
        self, bag: str | os.PathLike[str], *, rate: float = 1.0,
        as_fast_as_possible: bool = False, clock_hz: float = 0.0, loop: bool = False,
        topics: Iterable[str] | None = None, remap: Mapping[str, str] | None = None,
        start_offset_s: float = 0.0, node_name: str = "rotorcm_player", **node_kwargs: Any,
    ) -> None:
        if not rate > 0:
            msg = f"invalid rate {rate!r}: allowed > 0"
            raise BagError(msg)
        if not start_offset_s >= 0:
            msg = f"invalid start offset {start_offset_s!r} s: allowed >= 0"
            raise BagError(msg)
        if not clock_hz >= 0:
            msg = f"invalid clock rate {clock_hz!r} Hz: allowed >= 0"
            raise BagError(msg)
        self.reader = BagReader(bag)
        super().__init__(node_name, **node_kwargs)
        self.rate = float(rate)
        self.fast = bool(as_fast_as_possible)
        self.clock_period_ns = int(1e9 / clock_hz) if clock_hz > 0 else 0
        self.loop = bool(loop)
        self.start_offset_ns = int(round(start_offset_s * 1e9))
        self.remap = dict(remap or {})
        self.stats = PlayStats()
        self._stop = threading.Event()
        wanted = None if topics is None else set(topics)
        if wanted is not None:
            unknown = sorted(wanted - set(self.reader.topics))
            if unknown:
                msg = f"topic(s) not in bag {self.reader.path}: {unknown}"
                raise BagError(msg)
        self._pubs: dict[str, Any] = {}
        #: recorded topic -> re-encoder of payloads recorded with another definition
        self._upgrade: dict[str, Callable[[bytes], bytes]] = {}
        for name, info in self.reader.topics.items():
            if wanted is not None and name not in wanted:
                continue
            if name == CLOCK_TOPIC:
                self._skip(name, "a recorded /clock is never replayed (use --clock)")
                continue
            cls = message_class(info.msgtype)
            if cls is None:
                self._skip(name, f"message type {info.msgtype!r} is not installed")
                continue
            if info.serialization_format != "cdr":
                self._skip(name, f"serialization {info.serialization_format!r} is not cdr")
                continue
            convert, note = upgrader_for(self.reader.schema(name))
            if convert is None and note:
                self._skip(name, note)
                continue
            if convert is not None:
                self._upgrade[name] = convert
                self.get_logger().info(f"{name}: {note}")
            qos = to_rclpy(adapt_offer_to_recorded_offers(info.offered_qos))
            out = self.remap.get(name, name)
            self._pubs[name] = self.create_publisher(cls, out, qos)
            self.stats.published.setdefault(out, 0)
        if not self._pubs:
            self.reader.close()
            super().destroy_node()
            msg = f"nothing to play in {self.reader.path}: no topic with an installed type"
            raise BagError(msg)
        if not any(self.reader.topics[n].count for n in self._pubs):
            self.reader.close()
            super().destroy_node()
            msg = f"nothing to play in {self.reader.path}: the bag has no messages"
            raise BagError(msg)
        self._clock_pub = None
        if self.clock_period_ns:
            from rosgraph_msgs.msg import Clock

            self._clock_cls = Clock
            self._clock_pub = self.create_publisher(Clock, CLOCK_TOPIC, CLOCK_QOS)

    def _skip(self, name: str, reason: str) -> None:
        self.stats.skipped_topics[name] = reason
        self.get_logger().warning(f"skipping {name}: {reason}")

    @property
    def topic_publishers(self) -> dict[str, Any]:
        """Recorded topic → rclpy publisher."""
        return dict(self._pubs)

    def wait_for_subscribers(self, timeout_s: float) -> bool:
        """Wait (wall time) until every publisher has a matched subscription."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for n, p in self._pubs.items()
                   if self.reader.topics[n].count):
                return True
            if self._stop.wait(0.01):
                return False
        return False

    # ------------------------------------------------------------------- clock
    def _publish_clock(self, t_ns: int) -> None:
        if self._clock_pub is None:
            return
        msg = self._clock_cls()
        msg.clock.sec, msg.clock.nanosec = divmod(max(0, int(t_ns)), 1_000_000_000)
        self._clock_pub.publish(msg)
        self.stats.clock_messages += 1

    def _wait_until(self, target_wall_ns: int, wall0: int, bag0: int) -> bool:
        """Sleep until ``target_wall_ns`` publishing /clock; False if stopped."""
        while True:
            now = time.monotonic_ns()
            if now >= target_wall_ns:
                return True
            step = target_wall_ns - now
            if self.clock_period_ns:
                step = min(step, self.clock_period_ns)
            if self._stop.wait(step * 1e-9):
                return False
            if self.clock_period_ns:
                self._publish_clock(bag0 + int((time.monotonic_ns() - wall0) * self.rate))

    # -------------------------------------------------------------------- play
    def play(self) -> PlayStats:
        """Publish the bag (blocking; returns when done or stopped)."""
        t_start = time.monotonic()
        start = self.reader.start_ns + self.start_offset_ns
        names = list(self._pubs)
        while not self._stop.is_set():
            wall0 = time.monotonic_ns()
            bag0 = None
            last_clock = None
            for m in self.reader.messages(names, start_ns=start):
                if self._stop.is_set():
                    break
                if bag0 is None:
                    bag0 = m.log_time_ns
                    self._publish_clock(bag0)
                    last_clock = bag0
                if not self.fast:
                    target = wall0 + int((m.log_time_ns - bag0) / self.rate)
                    if not self._wait_until(target, wall0, bag0):
                        break
                elif self.clock_period_ns and m.log_time_ns - last_clock >= self.clock_period_ns:
                    self._publish_clock(m.log_time_ns)
                    last_clock = m.log_time_ns
                raw = self._payload(m.topic, m.raw)
                if raw is None:
                    continue
                self._pubs[m.topic].publish(raw)
                out = self.remap.get(m.topic, m.topic)
                self.stats.published[out] += 1
            self.stats.loops += 1
            if not self.loop:
                break
        self.stats.elapsed_s = time.monotonic() - t_start
        return self.stats

    def _payload(self, topic: str, raw: bytes) -> bytes | None:
        """``raw`` in the installed layout of its type: re-encoded when the bag defines the
        type otherwise (recorded before a message gained fields); None (the topic skipped
        from then on, with the reason) when such a payload does not decode."""
        convert = self._upgrade.get(topic)
        if convert is None:
            return None if topic in self.stats.skipped_topics else raw
        try:
            return convert(raw)
        except Exception as exc:  # rosbags raises several types
            self._skip(topic, f"payload does not decode by the bag's definition ({exc})")
            del self._upgrade[topic]
            return None

    def stop(self) -> None:
        """Make :meth:`play` return soon (thread-safe)."""
        self._stop.set()

    def destroy_node(self) -> None:
        """Stop, close the bag, destroy the node."""
        self.stop()
        self.reader.close()
        super().destroy_node()
