"""Real-time pacing of the simulator, on an injected clock: no node, no spinning, no sleep."""

from __future__ import annotations

import itertools

import pytest

from rotor_sim_node.pacing import BURST_S, LAG_AFTER_S, LAG_EVERY_S, Pacer
from rotorcm.clock import ManualClock
from rotorcm.errors import ParameterError


class FakeStream:
    """Chunks of ``chunk_s`` of stream time, each costing ``cost_s`` of the clock."""

    def __init__(self, clock: ManualClock, chunk_s: float = 0.1, cost_s: float = 0.0) -> None:
        self.clock, self.chunk_s, self.cost_s = clock, chunk_s, cost_s
        self.time_s = 0.0
        self.chunks = 0
        self.active = True

    def produce(self) -> bool:
        if not self.active:
            return False
        self.clock.advance(self.cost_s)
        self.time_s += self.chunk_s
        self.chunks += 1
        return True

    def burst(self, pacer: Pacer) -> str | None:
        return pacer.burst(lambda: self.time_s, self.chunk_s, self.produce)


def _warm(pacer: Pacer, stream: FakeStream) -> None:
    """The first chunk (numba compilation) is produced; the pace starts after it."""
    stream.clock.advance(stream.chunk_s)
    stream.burst(pacer)
    assert stream.chunks == 1


def test_chunks_follow_the_wall_clock_times_the_factor():
    """At factor 2, after 1 s of wall time 2 s of stream are due, not one chunk more."""
    clock = ManualClock(100.0)
    pacer, stream = Pacer(2.0, clock=clock), FakeStream(clock)
    assert not pacer.due(0.0, 0.1)
    clock.advance(0.05)
    assert pacer.due(0.0, 0.1)  # 0.05 s x 2 = 0.1 s of stream: the chunk ends at the target
    _warm(pacer, stream)
    clock.advance(1.0)
    assert stream.burst(pacer) is None
    assert stream.chunks == 1 + 20 and stream.time_s == pytest.approx(2.1)
    assert not pacer.due(stream.time_s, 0.1)


def test_first_chunk_compilation_is_not_a_stall():
    """A first chunk that took 10 s (numba) re-paces from its end: no catch-up burst."""
    clock = ManualClock()
    pacer, stream = Pacer(1.0, clock=clock), FakeStream(clock, cost_s=10.0)
    clock.advance(0.1)
    stream.burst(pacer)
    assert stream.chunks == 1
    stream.cost_s = 0.0
    assert stream.burst(pacer) is None and stream.chunks == 1  # nothing due yet
    clock.advance(0.1)
    stream.burst(pacer)
    assert stream.chunks == 2


def test_stall_catches_up_in_bursts_with_every_chunk():
    """After a 1 s stall at factor 1 every due chunk is produced (none skipped), within one
    burst budget per timer call."""
    clock = ManualClock()
    pacer, stream = Pacer(1.0, clock=clock), FakeStream(clock, chunk_s=0.01)
    _warm(pacer, stream)
    clock.advance(1.0)
    stream.cost_s = 0.004  # 2.5x real time: catching up
    bursts = 0
    while pacer.due(stream.time_s, stream.chunk_s):
        start = clock()
        stream.burst(pacer)
        assert clock() - start <= BURST_S + stream.cost_s + 1e-12
        bursts += 1
    assert bursts > 1
    assert stream.time_s == pytest.approx(pacer.target_s(), abs=0.01)


def test_lag_warning_after_the_grace_time_and_throttled():
    """A stream producing at half the factor warns once the lag persisted LAG_AFTER_S, then
    at most every LAG_EVERY_S; a stream that keeps up never warns."""
    clock = ManualClock()
    pacer, stream = Pacer(1.0, clock=clock), FakeStream(clock, chunk_s=0.01)
    _warm(pacer, stream)
    stream.cost_s = 0.02  # 0.01 s of stream per 0.02 s of wall: factor 0.5
    warnings = []
    while clock() < LAG_AFTER_S + 2 * LAG_EVERY_S + 0.5:
        text = stream.burst(pacer)
        if text:
            warnings.append((clock(), text))
        clock.advance(0.01)  # the timer period
    assert len(warnings) == 3, warnings
    assert warnings[0][0] >= LAG_AFTER_S
    assert all(b[0] - a[0] > LAG_EVERY_S for a, b in itertools.pairwise(warnings))
    # per timer call: 3 chunks (0.03 s of stream) in 0.06 s, then the 0.01 s period: 3/7
    assert "cannot keep real_time_factor 1: achieved 0.43" in warnings[0][1]
    fast = FakeStream(clock, chunk_s=0.01, cost_s=0.001)
    calm = Pacer(1.0, sim_time_s=0.0, clock=clock)
    end = clock() + 10.0
    while clock() < end:
        assert fast.burst(calm) is None
        clock.advance(0.02)


def test_factor_zero_runs_as_fast_as_possible_within_the_budget():
    clock = ManualClock()
    pacer, stream = Pacer(0.0, clock=clock), FakeStream(clock, cost_s=0.01)
    assert pacer.target_s() == float("inf") and pacer.achieved(1e6) is None
    assert stream.burst(pacer) is None
    assert stream.chunks == round(BURST_S / 0.01)


def test_repace_changes_the_rate_from_now_and_stop_ends_the_burst():
    clock = ManualClock()
    pacer, stream = Pacer(1.0, clock=clock), FakeStream(clock)
    _warm(pacer, stream)
    clock.advance(0.5)
    pacer.repace(4.0, stream.time_s)  # the half second at factor 1 is given up
    assert pacer.real_time_factor == 4.0 and not pacer.due(stream.time_s, 0.1)
    clock.advance(0.25)
    stream.active = False
    assert stream.burst(pacer) is None and stream.chunks == 1  # deactivated: nothing made
    stream.active = True
    stream.burst(pacer)
    assert stream.chunks == 1 + 10


@pytest.mark.parametrize("rtf", [-1.0, 1001.0, float("nan")])
def test_bad_factor_names_the_parameter(rtf):
    with pytest.raises(ParameterError, match="real_time_factor"):
        Pacer(rtf, clock=ManualClock())
    with pytest.raises(ParameterError, match="real_time_factor"):
        Pacer(1.0, clock=ManualClock()).repace(rtf, 0.0)
