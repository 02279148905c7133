"""ROS-side helpers of the recorder and player: QoS conversion, message classes.

QoS: conversion between rclpy QoS profiles and the bag's recorded offers.
The rmw enum values are shared, so the conversion is by value; durations map to
``(sec, nsec)`` with RMW_DURATION_INFINITE = (9223372036, 854775807).
"""

from __future__ import annotations

import importlib
from typing import Any

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from rotorcm.bag.qos import (
    DURATION_DEFAULT,
    DURATION_INFINITE,
    Durability,
    History,
    Liveliness,
    QosProfile,
    Reliability,
)

__all__ = ["TopicDiscovery", "discovered_topic", "from_rclpy", "message_class", "to_rclpy"]


def _ns_pair(d: Duration) -> tuple[int, int]:
    ns = int(d.nanoseconds)
    return divmod(ns, 1_000_000_000) if ns >= 0 else DURATION_DEFAULT


def from_rclpy(profile: QoSProfile) -> QosProfile:
    """Bag offer from an rclpy profile (e.g. ``TopicEndpointInfo.qos_profile``)."""
    return QosProfile(
        history=History(int(profile.history)),
        depth=int(profile.depth),
        reliability=Reliability(int(profile.reliability)),
        durability=Durability(int(profile.durability)),
        deadline=_ns_pair(profile.deadline),
        lifespan=_ns_pair(profile.lifespan),
        liveliness=Liveliness(int(profile.liveliness)),
        liveliness_lease_duration=_ns_pair(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def _duration(t: tuple[int, int]) -> Duration | None:
    if t in (DURATION_DEFAULT, DURATION_INFINITE):
        return None
    return Duration(seconds=t[0], nanoseconds=t[1])


def to_rclpy(profile: QosProfile, *, depth: int | None = None) -> QoSProfile:
    """rclpy profile for a bag profile; default/infinite durations stay unset.

    ``depth`` overrides the history depth (KEEP_LAST).
    """
    history = HistoryPolicy(int(profile.history))
    if history not in (HistoryPolicy.KEEP_LAST, HistoryPolicy.KEEP_ALL):
        history = HistoryPolicy.KEEP_LAST
    qos = QoSProfile(
        history=history,
        depth=max(1, int(depth if depth is not None else profile.depth)),
        reliability=ReliabilityPolicy(int(profile.reliability)),
        durability=DurabilityPolicy(int(profile.durability)),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )
    for name in ("deadline", "lifespan", "liveliness_lease_duration"):
        d = _duration(getattr(profile, name))
        if d is not None:
            setattr(qos, name, d)
    if profile.liveliness == Liveliness.MANUAL_BY_TOPIC:
        qos.liveliness = LivelinessPolicy.MANUAL_BY_TOPIC
    return qos


def message_class(msgtype: str) -> type | None:
    """rclpy message class of ``pkg/msg/Type`` (``importlib``), or None if not installed."""
    pkg, _, rest = msgtype.partition("/")
    sub, _, name = rest.partition("/")
    if not (pkg and sub and name):
        return None
    try:
        module = importlib.import_module(f"{pkg}.{sub}")
    except ImportError:
        return None
    cls = getattr(module, name, None)
    if cls is None and sub == "srv" and "_" in name:  # service event: pkg/srv/Svc_Event
        base, _, part = name.rpartition("_")
        cls = getattr(getattr(module, base, None), part, None)
    return cls if isinstance(cls, type) else None


def discovered_topic(node, name: str, types: list[str]) -> tuple[str, type, list] | str | None:
    """A discovered topic, ready to subscribe raw: ``(msgtype, class, publisher infos)``.

    A ``str`` is why the topic can never be used (several types, a type not installed): skip
    it for good. None: nothing publishes it yet (only subscribers, e.g. our own): look again
    at the next discovery. ``node`` is the :class:`rclpy.node.Node` that discovered it.
    """
    if len(types) != 1:
        return f"more than one type on the topic: {types}"
    msgtype = types[0]
    cls = message_class(msgtype)
    if cls is None:
        return f"message type {msgtype} is not installed"
    infos = node.get_publishers_info_by_topic(name)
    return (msgtype, cls, infos) if infos else None


class TopicDiscovery:
    """Graph discovery of a node that subscribes to topics as they appear (the recorder, the
    Foxglove bridge's graph source): mixed into an :class:`rclpy.node.Node`.

    :meth:`_discover` (run from a timer) takes every topic not yet subscribed, skipped or
    excluded that :meth:`_wants` names, and hands it to :meth:`_add` once something
    publishes it; a topic that can never be used (several types, a type not installed) is
    skipped for good with one warning ``not <skip_verb> NAME: reason``. The node sets
    ``excluded``, ``_subs`` and ``_skipped``.
    """

    skip_verb = "subscribing"
    excluded: set[str]
    _subs: dict
    _skipped: set[str]

    def _wants(self, name: str) -> bool:
        """Whether the topic ``name`` (resolved) is to be subscribed."""
        raise NotImplementedError

    def _add(self, name: str, msgtype: str, cls: Any, infos: list) -> None:
        """Subscribe to ``name`` of type ``msgtype`` (message class ``cls``) offered by the
        publishers ``infos``."""
        raise NotImplementedError

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():  # type: ignore[attr-defined]
            if name in self._subs or name in self._skipped or name in self.excluded:
                continue
            if self._wants(name):
                self._subscribe(name, types)

    def _skip(self, name: str, reason: str) -> None:
        self._skipped.add(name)
        self.get_logger().warning(f"not {self.skip_verb} {name}: {reason}")  # type: ignore[attr-defined]

    def _subscribe(self, name: str, types: list[str]) -> None:
        found = discovered_topic(self, name, types)
        if isinstance(found, str):
            self._skip(name, found)
        elif found is not None:  # None: only subscribers so far; look again next time
            self._add(name, *found)
