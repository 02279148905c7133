"""The injected manual clock of the core's time-keeping objects."""

from __future__ import annotations

import pytest

from rotorcm.clock import ManualClock
from rotorcm.errors import ParameterError


def test_manual_clock_moves_only_when_advanced():
    clock = ManualClock(5.0)
    assert clock() == clock() == 5.0
    assert clock.advance(0.5) == 5.5 and clock() == 5.5
    assert clock.advance(0.0) == 5.5


@pytest.mark.parametrize("dt", [-0.1, float("inf"), float("nan")])
def test_manual_clock_never_goes_back(dt):
    clock = ManualClock()
    with pytest.raises(ParameterError, match="dt_s"):
        clock.advance(dt)
    assert clock() == 0.0
