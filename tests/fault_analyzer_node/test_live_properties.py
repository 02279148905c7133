"""Property test (hypothesis): random and malformed chunks never raise anything but
RotorcmError from decode_block, analyze and LiveAnalyzer (issue 17).

Before issue 17 a chunk with ``channel_names = []`` and ``samples_per_channel = 500``
decoded to a (0, 500) block and analyze() raised a bare ValueError (argmax of an empty
sequence), which killed the analyzer node's worker thread. Derandomized (a fixed example
sequence per test), so CI is reproducible; a few seconds in all. hypothesis is pinned in
requirements.txt (``make test`` installs it).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.live import LiveAnalyzer
from rotorcm.bearings import load_preset
from rotorcm.errors import RotorcmError
from rotorcm.messages import VIBRATION_TYPE, _cls, decode_block
from rotorcm.typestore import serialize

JIS = load_preset("jis6306")
PROFILE = settings(max_examples=80, deadline=None, derandomize=True, database=None,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
#: plausible rates (so that records reach the analysis) as often as odd and random ones
rates = st.one_of(st.sampled_from([1000.0, 2000.0, 5000.0]),
                  st.sampled_from([0.0, -1.0, 1e-300, 1.0, 100.0, 1e9, 1e300, float("nan"),
                                   float("inf")]), floats)


@st.composite
def chunks(draw) -> bytes:
    """CDR bytes of a VibrationChunk with arbitrary (type-valid) field values, the sample
    count consistent or not with channels × samples_per_channel."""
    names = draw(st.lists(st.sampled_from(["x", "y", "disc_x", "", "a b"]), max_size=3))
    per = draw(st.one_of(st.just(500), st.integers(0, 600)))
    n = draw(st.one_of(st.just(len(names) * per), st.integers(0, 1300)))
    kind = draw(st.sampled_from(["sine", "zero", "const", "random", "nan"]))
    t = np.arange(n)
    if kind == "sine":
        samples = 1e-6 * np.sin(2 * np.pi * t / 40.0)
    elif kind == "zero":
        samples = np.zeros(n)
    elif kind == "const":
        samples = np.full(n, draw(floats))
    elif kind == "nan":
        samples = np.where(t % 7 == 0, np.nan, 1e-6 * np.cos(t / 3.0))
    else:
        samples = draw(hnp.arrays(np.float64, n, elements=floats))
    time_cls = _cls("builtin_interfaces/msg/Time")
    header = _cls("std_msgs/msg/Header")(
        stamp=time_cls(sec=draw(st.integers(-2**31, 2**31 - 1)),
                       nanosec=draw(st.integers(0, 2**32 - 1))), frame_id="f")
    msg = _cls(VIBRATION_TYPE)(
        header=header, quantity=draw(st.integers(0, 255)), unit=draw(st.sampled_from(
            ["m", "m/s", "g", ""])), sample_rate_hz=draw(rates),
        first_sample_index=draw(st.one_of(st.integers(0, 10**6), st.integers(0, 2**64 - 1))),
        samples_per_channel=per, channel_names=names, samples=samples)
    return serialize(msg, VIBRATION_TYPE)


def _decode(raw: bytes):
    try:
        return decode_block(raw)
    except RotorcmError:
        return None


@PROFILE
@given(st.one_of(st.binary(max_size=300), chunks()))
def test_decode_block_raises_only_rotorcm_errors(raw):
    block = _decode(raw)  # anything else than a RotorcmError fails the test
    if block is not None:
        assert block.samples.shape == (len(block.channel_names), block.n_samples)
        assert block.channel_names and block.n_samples > 0


@PROFILE
@given(chunks(), st.one_of(st.sampled_from([25.0, 50.0]), st.none(),
                          st.sampled_from([0.5, 1e4]), floats))
def test_analyze_raises_only_rotorcm_errors(raw, shaft_hz):
    block = _decode(raw)
    if block is None:
        return
    try:
        d = analyze(block, bearing=JIS, shaft_hz=shaft_hz)
    except RotorcmError:
        return
    assert d.faults == [] or d.has_verdict  # a fault verdict only on usable data
    if not d.sensor.ok:
        assert not d.has_verdict and not d.healthy


@PROFILE
@given(st.lists(chunks(), min_size=1, max_size=6), st.sampled_from([0.0, 25.0]))
def test_live_analyzer_never_dies(raws, shaft_hz):
    """push_block and step raise only RotorcmError (run_step turns those into the status
    ERROR "analysis failed"); status never raises."""
    live = LiveAnalyzer(bearing=JIS, window_s=0.05, hop_s=0.05,
                        config=AnalyzerConfig(window_s=0.05), shaft_speed_hz=shaft_hz)
    for i, raw in enumerate(raws):
        block = _decode(raw)
        if block is None:
            continue
        try:
            live.push_block(block, float(i))
        except RotorcmError:
            continue
        if live.ready():
            try:
                live.step()
            except RotorcmError as exc:
                live.failure = str(exc)  # what run_step records
                assert live.status(float(i)).message == f"analysis failed: {exc}"
        live.status(float(i) + 0.5)
