"""rotorcm.validation: the checks every parameter dataclass uses (ParameterError names all)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorcm.errors import ParameterError
from rotorcm.validation import check_choice, check_finite, check_int, check_range


@pytest.mark.parametrize("good", [0, 1.5, "2.5", np.float32(3.0), -1e300])
def test_finite_values_come_back_as_float(good):
    v = check_finite("x", good)
    assert isinstance(v, float) and v == float(good)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "abc", None, [1.0]])
def test_non_finite_or_non_numbers_are_refused_by_name(bad):
    with pytest.raises(ParameterError) as err:
        check_finite("clearance_m", bad)
    assert err.value.name == "clearance_m" and err.value.allowed == "a finite real number"


def test_range_bounds_closed_and_open():
    assert check_range("x", 0.0, 0.0, 1.0) == 0.0
    assert check_range("x", 1.0, 0.0, 1.0) == 1.0
    with pytest.raises(ParameterError, match=r"allowed \(0, 1\]"):
        check_range("x", 0.0, 0.0, 1.0, lo_open=True)
    with pytest.raises(ParameterError, match=r"allowed \[0, 1\)"):
        check_range("x", 1.0, 0.0, 1.0, hi_open=True)
    with pytest.raises(ParameterError, match=r"invalid parameter speed_hz=-2\.0"):
        check_range("speed_hz", -2.0, 0.0)
    with pytest.raises(ParameterError):
        check_range("x", math.nan)  # NaN is never inside an interval


def test_integers_refuse_bools_and_fractions():
    assert check_int("n", 3, 1, 5) == 3
    assert check_int("n", 4.0) == 4 and isinstance(check_int("n", 4.0), int)
    for bad in (True, 2.5, "3", None):
        with pytest.raises(ParameterError, match="an integer"):
            check_int("n", bad)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"integer in \[1, inf\]"):
        check_int("n", 0, 1)
    with pytest.raises(ParameterError, match=r"integer in \[-inf, 2\]"):
        check_int("n", 3, None, 2)


def test_choice_lists_the_options():
    assert check_choice("model", "gas_journal", ("ball_bearing", "gas_journal")) == "gas_journal"
    with pytest.raises(ParameterError) as err:
        check_choice("model", "magnetic", iter(["ball_bearing", "gas_journal"]))
    assert err.value.allowed == "one of ball_bearing, gas_journal"
    assert err.value.value == "magnetic"
