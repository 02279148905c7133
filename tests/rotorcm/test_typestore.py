"""rotorcm.typestore: the rotorcm_msgs types registered from the .msg sources, CDR round trips."""

from __future__ import annotations

import pytest

from rotorcm.paths import msgs_dir
from rotorcm.typestore import PACKAGE, deserialize, msgdef, serialize, type_hash, typestore

PEAK = f"{PACKAGE}/msg/SpectralPeak"


def test_every_msg_source_is_registered_once():
    names = sorted(p.stem for p in (msgs_dir() / "msg").glob("*.msg"))
    assert "VibrationChunk" in names
    store = typestore()
    assert store is typestore()  # cached
    assert all(f"{PACKAGE}/msg/{n}" in store.types for n in names)


def test_cdr_round_trip_keeps_every_field():
    cls = typestore().types[PEAK]
    msg = cls(frequency_hz=24.75, amplitude=3.5e-6, label="1X", spectrum="amplitude",
              channel="disc_x")
    raw = serialize(msg, PEAK)
    assert raw[:4] == b"\x00\x01\x00\x00"  # CDR little-endian encapsulation header
    back = deserialize(memoryview(raw), PEAK)
    assert (back.frequency_hz, back.amplitude, back.label, back.spectrum, back.channel) == (
        24.75, 3.5e-6, "1X", "amplitude", "disc_x")


def test_schema_text_lists_the_dependencies_and_hashes_differ_by_type():
    text = msgdef(f"{PACKAGE}/msg/FaultReport")
    assert "MSG: std_msgs/Header" in text and f"MSG: {PACKAGE}/FaultHypothesis" in text
    h = type_hash(PEAK)
    assert h.startswith("RIHS01_") and len(h) == 7 + 64
    assert h != type_hash(f"{PACKAGE}/msg/Spectrum")


def test_unknown_types_are_refused():
    with pytest.raises(KeyError):
        serialize(object(), f"{PACKAGE}/msg/NoSuchType")
