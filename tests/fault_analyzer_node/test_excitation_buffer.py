"""fault_analyzer_node.excitation_buffer: force and response aligned on the sample index."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.excitation_buffer import ExcitationBuffer
from fault_analyzer_node.identification_harmonic import IdentificationError
from rotorcm.errors import ParameterError, SignalError
from rotorcm.signals import Quantity, VibrationBlock

FS = 100.0
RESP = ("journal_l_x", "journal_l_y")


def _block(first: int, n: int, names: tuple[str, ...], *, fs: float = FS,
           quantity: Quantity = Quantity.FORCE) -> VibrationBlock:
    idx = first + np.arange(n, dtype=np.float64)
    samples = np.vstack([idx + 1000.0 * k for k in range(len(names))])  # value = its index
    return VibrationBlock(0, "m", quantity, quantity.si_unit, fs, first, names, samples)


def _force(first: int, n: int, **kw) -> VibrationBlock:
    return _block(first, n, ("force_x", "force_y"), **kw)


def _resp(first: int, n: int, **kw) -> VibrationBlock:
    return _block(first, n, ("disc_x", *RESP), quantity=Quantity.DISPLACEMENT, **kw)


def test_the_common_index_range_is_returned_aligned():
    buf = ExcitationBuffer(capacity_s=10.0, response_channels=RESP)
    buf.push_force(_force(0, 50))
    buf.push_force(_force(50, 50))
    buf.push_response(_resp(20, 100))
    t, f, r = buf.arrays()
    np.testing.assert_array_equal(t, np.arange(20, 100) / FS)
    np.testing.assert_array_equal(f[0], np.arange(20, 100))  # force_x
    np.testing.assert_array_equal(r[0], np.arange(20, 100) + 1000.0)  # journal_l_x, not disc_x
    t, f, _ = buf.arrays(window_s=0.3)
    assert t.size == 30 and f[1, 0] == 70 + 1000.0


def test_capacity_drops_whole_old_chunks_and_a_gap_restarts():
    buf = ExcitationBuffer(capacity_s=0.5, response_channels=RESP)  # 50 samples at 100 Hz
    for k in range(5):
        buf.push_force(_force(20 * k, 20))
        buf.push_response(_resp(20 * k, 20))
    t, _, _ = buf.arrays()
    assert 50 <= t.size < 70 and t[-1] == pytest.approx(99 / FS)
    buf.push_force(_force(500, 20))  # a gap in the force stream: the old force is gone
    with pytest.raises(SignalError, match="do not overlap"):
        buf.arrays()


def test_missing_or_mismatched_streams_are_named():
    buf = ExcitationBuffer(capacity_s=1.0, response_channels=RESP)
    with pytest.raises(SignalError, match="no force"):
        buf.arrays()
    buf.push_force(_force(0, 20))
    with pytest.raises(SignalError, match="no response"):
        buf.arrays()
    buf.push_response(_resp(0, 20, fs=200.0))
    with pytest.raises(SignalError, match="differ"):
        buf.arrays()
    with pytest.raises(IdentificationError, match="not both present"):
        buf.push_response(_force(0, 20))
    with pytest.raises(ParameterError, match="capacity_s"):
        ExcitationBuffer(capacity_s=0.0, response_channels=RESP)
