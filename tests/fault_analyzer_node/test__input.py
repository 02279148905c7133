"""fault_analyzer_node._input: input coercion with a SignalError that says why."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node._input import as_float_array, channel_list, check_rate, result_dtype
from rotorcm.errors import SignalError


def test_float32_is_kept_everything_else_becomes_float64():
    assert result_dtype(np.zeros(2, np.float32)) == np.float32
    for dt in (np.float64, np.int16, np.float16, np.bool_):
        assert result_dtype(np.zeros(2, dt)) == np.float64


def test_integers_become_float_and_floats_pass_unchanged():
    x = as_float_array([1, 2, 3], "x")
    assert x.dtype == np.float64 and x.tolist() == [1.0, 2.0, 3.0]
    y = np.zeros((2, 4), np.float32)
    assert as_float_array(y, "y") is y


@pytest.mark.parametrize(("x", "kw", "why"), [
    (np.array(["a", "b"]), {}, "real numbers"),
    (np.zeros(3, complex), {}, "real numbers"),
    (np.zeros((2, 2, 2)), {}, "1 or 2 dimensions"),
    (np.zeros((3, 4)), {"ndim": (1,)}, "1 dimensions"),
    (np.zeros(3), {"min_samples": 4}, "at least 4 samples"),
    (np.array([0.0, np.nan, np.inf]), {}, "holds 2 NaN/inf"),
])
def test_bad_samples_are_refused_with_the_reason(x, kw, why):
    with pytest.raises(SignalError, match=why):
        as_float_array(x, "samples", **kw)


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "fast", None])
def test_sample_rate_must_be_finite_and_positive(bad):
    with pytest.raises(SignalError, match="sample_rate_hz"):
        check_rate(bad)


def test_sample_rate_text_is_a_number():
    assert check_rate("2000") == 2000.0


def test_channel_lists_drop_blanks():
    assert channel_list("journal_l_x, journal_l_y") == ("journal_l_x", "journal_l_y")
    assert channel_list(" , a,,b ") == ("a", "b")
    assert channel_list("") == ()
