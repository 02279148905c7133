"""QoS offers: v8/v9 parsing, v9 emission, rosbag2's request and offer adaptation."""

from __future__ import annotations

import pytest
import yaml

from rotorcm.bag.qos import (
    DEFAULT_PROFILE,
    DURATION_INFINITE,
    Durability,
    History,
    QosProfile,
    Reliability,
    adapt_offer_to_recorded_offers,
    adapt_request_to_offers,
    dump_offers,
    parse_offers,
)
from rotorcm.bag.synthetic import RELIABLE_OFFER, SENSOR_OFFER
from rotorcm.errors import BagError

V8 = ("- history: 3\n  depth: 0\n  reliability: 2\n  durability: 1\n  deadline:\n    sec: 0\n"
      "    nsec: 0\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n"
      "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
      "  avoid_ros_namespace_conventions: false")


def test_v8_int_enums_and_foxy_infinity():
    """Integer enums map to rmw values; Fast DDS's Foxy 'infinite' becomes INFINITE."""
    (p,) = parse_offers(V8)
    assert (p.history, p.reliability, p.durability) == (
        History.UNKNOWN, Reliability.BEST_EFFORT, Durability.TRANSIENT_LOCAL)
    assert p.lifespan == DURATION_INFINITE and p.deadline == (0, 0)


def test_v9_string_roundtrip():
    """dump_offers → parse_offers is the identity; text uses v9 string enums."""
    offers = (SENSOR_OFFER, RELIABLE_OFFER)
    text = dump_offers(offers)
    assert "reliability: best_effort" in text and "history: unknown" in text
    assert parse_offers(text) == offers
    assert parse_offers(yaml.safe_load(text)) == offers  # v9 list form
    assert parse_offers("") == () and parse_offers("[]") == () and parse_offers(None) == ()


@pytest.mark.parametrize("bad", ["- history: 3\n  reliability: sideways", "{a: 1}", "- 5",
                                 "- history: 1\n  deadline: 7"])
def test_bad_offers_raise(bad):
    """Unknown enum names, non-lists, bad durations → BagError naming the field."""
    with pytest.raises(BagError, match=r"QoS|list"):
        parse_offers(bad)


def test_profile_validation():
    """Enum fields accept ints/names; bad depth or duration raise."""
    assert QosProfile(reliability=2).reliability is Reliability.BEST_EFFORT
    with pytest.raises(BagError, match="depth"):
        QosProfile(depth=-1)
    with pytest.raises(BagError, match="deadline"):
        QosProfile(deadline=(1,))


def test_request_reliable_only_if_all_publishers_offer_it():
    """rosbag2 recorder rule: one best-effort publisher makes the request best effort."""
    assert adapt_request_to_offers([RELIABLE_OFFER]).reliability is Reliability.RELIABLE
    mixed = adapt_request_to_offers([RELIABLE_OFFER, SENSOR_OFFER])
    assert mixed.reliability is Reliability.BEST_EFFORT
    assert mixed.durability is Durability.VOLATILE
    latched = QosProfile(durability=Durability.TRANSIENT_LOCAL)
    assert adapt_request_to_offers([latched]).durability is Durability.TRANSIENT_LOCAL
    assert adapt_request_to_offers([]) == DEFAULT_PROFILE


def test_offer_adapted_to_recorded_offers():
    """rosbag2 player rule: same offers → first one with default history; else default."""
    played = adapt_offer_to_recorded_offers([SENSOR_OFFER, SENSOR_OFFER])
    assert played.reliability is Reliability.BEST_EFFORT
    assert (played.history, played.depth) == (History.KEEP_LAST, 10)
    assert adapt_offer_to_recorded_offers([SENSOR_OFFER, RELIABLE_OFFER]) == DEFAULT_PROFILE
    assert adapt_offer_to_recorded_offers([]).reliability is Reliability.RELIABLE
