"""The live ROS graph into the Foxglove bridge (rclpy shell of ``rotorcm view``).

:class:`GraphSource` discovers topics by a timer (publishers may appear later), subscribes
to each with ``raw=True`` (the CDR bytes, never deserialized here) and a QoS adapted to the
publishers' offers, as the recorder does (best effort when any publisher offers only best
effort: the sensor topics), and forwards every message to the bridge with the rmw receive
time as log time. The schema is the installed interface's ``.msg`` text with its
dependencies (:func:`rotorcm.bag.schemas.schema_for`), as rosbag2 stores it.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from rclpy.node import Node

from rotorcm.apps.view.bridge import FoxgloveBridge
from rotorcm.bag.qos import adapt_request_to_offers
from rotorcm.bag.schemas import schema_for
from rotorcm.ros.bagtools import TopicDiscovery, from_rclpy, to_rclpy

__all__ = ["GraphSource"]


class GraphSource(TopicDiscovery, Node):
    """Bridge every topic of the graph (or the ``topics`` given) to ``bridge``.

    Parameters
    ----------
    bridge : FoxgloveBridge
        Running server the messages go to.
    topics : iterable of str
        Only these topics (relative names resolve in the node's namespace); empty = all.
    exclude : iterable of str
        Topics never bridged.
    discovery_period_s : float
        Period of the topic discovery timer (s).
    **node_kwargs
        Passed to :class:`rclpy.node.Node` (``context``, ``namespace``).
    """

    def __init__(self, bridge: FoxgloveBridge, *, topics: Iterable[str] = (),
                 exclude: Iterable[str] = (), discovery_period_s: float = 0.5,
                 node_name: str = "rotorcm_view", **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.bridge = bridge
        self.wanted = {self.resolve_topic_name(t) for t in topics}
        self.excluded = {self.resolve_topic_name(t) for t in exclude}
        self.counts: dict[str, int] = {}
        self._subs: dict[str, Any] = {}
        self._skipped: set[str] = set()
        self._discover()
        self._timer = self.create_timer(float(discovery_period_s), self._discover)

    skip_verb = "serving"

    def _wants(self, name: str) -> bool:
        return not self.wanted or name in self.wanted

    def _add(self, name: str, msgtype: str, cls: Any, infos: list) -> None:
        if not self.bridge.add_topic(name, msgtype, schema_for(msgtype).data):
            self._skip(name, f"no message definition for {msgtype}")
            return
        offers = [from_rclpy(i.qos_profile) for i in infos]
        qos = to_rclpy(adapt_request_to_offers(offers), depth=100)
        self.counts[name] = 0

        def callback(raw: bytes, info: dict[str, Any], topic: str = name) -> None:
            stamp = int(info.get("received_timestamp") or self.get_clock().now().nanoseconds)
            self.counts[topic] += 1
            self.bridge.publish(topic, raw, stamp)

        # rclpy calls a 2-argument callback with the message info (its stubs know 1 argument)
        self._subs[name] = self.create_subscription(cls, name, callback, qos,  # type: ignore[arg-type]
                                                    raw=True)
        self.get_logger().info(f"serving {name} [{msgtype}] ({qos.reliability.name.lower()})")
