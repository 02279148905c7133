"""Recorder node: ROS 2 topics → rosbag2 MCAP bag, raw CDR bytes unchanged.

Thin shell over :class:`rotorcm.bag.writer.BagWriter`, following rosbag2's recorder
(ros-conventions §1): serialized (``raw=True``) subscriptions with the 2-argument
callback; MCAP ``log_time`` = rmw ``received_timestamp`` (or ``now()`` with
``use_sim_time``), ``publish_time`` = ``source_timestamp``; the publishers' real
offers (``get_publishers_info_by_topic``) are stored, and the subscription is RELIABLE
only if every publisher offers it (:func:`rotorcm.bag.qos.adapt_request_to_offers`).
Topics are (re)discovered by a timer, so publishers may appear later. Dropped
vibration samples are counted per topic (:class:`rotorcm.bag.drops.DropCounter`).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Iterable, Mapping
from typing import Any

from rclpy.node import Node
from rclpy.qos import HistoryPolicy

from rotorcm.bag.drops import DropCounter
from rotorcm.bag.qos import adapt_request_to_offers
from rotorcm.bag.writer import BagWriter, Compression
from rotorcm.messages import VIBRATION_TYPE
from rotorcm.ros.bagtools import TopicDiscovery, from_rclpy, to_rclpy

__all__ = ["DEFAULT_FLUSH_PERIOD_S", "NOISE_TOPICS", "Recorder"]

#: graph housekeeping topics skipped with ``skip_noise=True``
NOISE_TOPICS = frozenset({"/rosout", "/parameter_events"})
_log = logging.getLogger("rotorcm.bag")
#: default period of chunk closing (s): what a SIGKILL can lose (issue 17: ≥ 97 % of 5 s)
DEFAULT_FLUSH_PERIOD_S = 0.1


class Recorder(TopicDiscovery, Node):
    """Record topics of the graph into a new bag.

    Parameters
    ----------
    output : str or PathLike
        New bag directory.
    topics : iterable of str
        Topics to record (relative names resolve in the node's namespace).
    all_topics : bool
        Record every topic (discovered every ``discovery_period_s``).
    compression : str
        ``none``, ``zstd`` or ``lz4`` chunk compression.
    skip_noise : bool
        With ``all_topics``: skip :data:`NOISE_TOPICS`.
    exclude : iterable of str
        Topics never recorded.
    discovery_period_s : float
        Period of the topic discovery timer (s).
    flush_period_s : float
        Close the open chunk at least this often (s), bounding what a crash can lose to
        about this much of the stream; 0 = only when the chunk is full. Checked by a timer
        and after every message, so a busy executor does not stretch it. Default
        :data:`DEFAULT_FLUSH_PERIOD_S` (0.1 s: a SIGKILL after 5 s keeps ≥ 97 %).
    depth : int, optional
        Subscription history depth (KEEP_LAST); default None = KEEP_ALL, so a burst
        the recorder cannot take at once is queued, not overwritten (history does not
        affect QoS compatibility, so any publisher still matches).
    custom_data : mapping, optional
        Stored in the bag's ``custom_data``.
    **node_kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``namespace``,
        ``parameter_overrides`` such as ``use_sim_time``).
    """

    def __init__(
        self, output: str | os.PathLike[str], *, topics: Iterable[str] = (),
        all_topics: bool = False, compression: Compression | str = Compression.NONE,
        skip_noise: bool = False, exclude: Iterable[str] = (), discovery_period_s: float = 0.2,
        flush_period_s: float = DEFAULT_FLUSH_PERIOD_S, depth: int | None = None,
        custom_data: Mapping[str, str] | None = None, node_name: str = "rotorcm_recorder",
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        self.writer = BagWriter(output, compression=compression, custom_data=custom_data)
        self.all_topics = bool(all_topics)
        self.wanted = {self.resolve_topic_name(t) for t in topics}
        self.excluded = {self.resolve_topic_name(t) for t in exclude}
        if skip_noise:
            self.excluded |= NOISE_TOPICS
        self.depth = None if depth is None else int(depth)
        self.drops = DropCounter()
        self.counts: dict[str, int] = {}
        self._vibration: set[str] = set()
        self._subs: dict[str, Any] = {}
        self._skipped: set[str] = set()
        self._lock = threading.Lock()
        self._stopped = False
        self._use_sim_time = bool(self.get_parameter("use_sim_time").value)
        self._discover()
        self._timer = self.create_timer(float(discovery_period_s), self._discover)
        self._flush_period_s = float(flush_period_s)
        self._last_flush = time.monotonic()
        self._flush_timer = (self.create_timer(self._flush_period_s, self._flush)
                             if flush_period_s > 0 else None)

    # --------------------------------------------------------------- discovery
    skip_verb = "recording"

    def _discover(self) -> None:
        if not self._stopped:
            super()._discover()

    def _wants(self, name: str) -> bool:
        return self.all_topics or name in self.wanted

    def _add(self, name: str, msgtype: str, cls: Any, infos: list) -> None:
        offers = [from_rclpy(i.qos_profile) for i in infos]
        type_hash = str(infos[0].topic_type_hash)
        with self._lock:
            self.writer.add_topic(name, msgtype, offers, type_hash=type_hash or None)
            self.counts[name] = 0
        if msgtype == VIBRATION_TYPE:
            self._vibration.add(name)
        qos = to_rclpy(adapt_request_to_offers(offers), depth=self.depth or 1000)
        if self.depth is None:
            qos.history = HistoryPolicy.KEEP_ALL

        def callback(raw: bytes, info: dict[str, Any], topic: str = name) -> None:
            self._on_message(topic, raw, info)

        # rclpy calls a 2-argument callback with the message info (its stubs know 1 argument)
        self._subs[name] = self.create_subscription(cls, name, callback, qos,  # type: ignore[arg-type]
                                                    raw=True)
        self.get_logger().info(f"recording {name} [{msgtype}] "
                               f"({qos.reliability.name.lower()})")

    # ---------------------------------------------------------------- messages
    def _on_message(self, topic: str, raw: bytes, info: dict[str, Any]) -> None:
        received = int(info.get("received_timestamp") or 0)
        log_time = self.get_clock().now().nanoseconds if self._use_sim_time else received
        source = int(info.get("source_timestamp") or log_time)
        with self._lock:
            if self._stopped:
                return
            self.writer.write(topic, log_time, raw, source)
            self.counts[topic] += 1
            if self._flush_period_s > 0 \
                    and time.monotonic() - self._last_flush >= self._flush_period_s:
                self._flush_locked()
        if topic in self._vibration:
            missing = self.drops.feed(topic, raw)
            if missing:
                self.get_logger().warning(f"{topic}: {missing} samples dropped before "
                                          f"this chunk", throttle_duration_sec=1.0)

    def _flush(self) -> None:
        with self._lock:
            self._flush_locked()

    def _flush_locked(self) -> None:
        """Close the open chunk (the caller holds the lock)."""
        self._last_flush = time.monotonic()
        if not self._stopped and self.writer.message_count:
            self.writer.flush()

    # -------------------------------------------------------------------- stop
    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(self.counts.values())

    def stop(self) -> dict[str, int]:
        """Stop recording, finish the bag (summary, metadata.yaml); returns counts per topic.

        Safe to call more than once and after the context was shut down.
        """
        for timer in (self._timer, self._flush_timer):
            if timer is not None:
                timer.cancel()
        with self._lock:
            if not self._stopped:
                self._stopped = True
                self.writer.close()
        for line in self.drops.report():
            _log.info("dropped vibration samples: %s", line)
        return dict(self.counts)

    def destroy_node(self) -> None:
        """Finish the bag, then destroy the node."""
        self.stop()
        super().destroy_node()
