"""Validation helpers for frozen parameter dataclasses (raise ParameterError)."""

from __future__ import annotations

import math
from collections.abc import Iterable

from rotorcm.errors import ParameterError

__all__ = ["check_choice", "check_finite", "check_int", "check_range"]


def check_finite(name: str, value: object) -> float:
    """Return ``float(value)`` or raise if it is not a finite real number.

    Raises
    ------
    ParameterError
        ``value`` is not a real number or not finite (NaN, ±inf).
    """
    try:
        v = float(value)  # type: ignore[arg-type]  # anything else raises below
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite real number") from None
    if not math.isfinite(v):
        raise ParameterError(name, value, "a finite real number")
    return v


def check_range(
    name: str,
    value: object,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``float(value)`` if it lies in the interval, else raise ParameterError.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : float
        Value to check.
    lo, hi : float
        Interval bounds (inclusive unless ``lo_open`` / ``hi_open``).

    Raises
    ------
    ParameterError
        ``value`` is not a finite real number or lies outside the interval.
    """
    v = check_finite(name, value)
    bad_lo = v <= lo if lo_open else v < lo
    bad_hi = v >= hi if hi_open else v > hi
    if bad_lo or bad_hi:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ParameterError(name, value, f"{left}{lo:g}, {hi:g}{right}")
    return v


def check_int(name: str, value: int, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``int(value)`` if it is an integer in [lo, hi], else raise ParameterError.

    Raises
    ------
    ParameterError
        ``value`` is not an integer (booleans and non-integral numbers included) or lies outside
        [lo, hi].
    """
    if isinstance(value, bool) or not (
        isinstance(value, int) or (isinstance(value, float) and value.is_integer())
    ):
        raise ParameterError(name, value, "an integer")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        raise ParameterError(name, value, f"integer in [{lo_s}, {hi_s}]")
    return v


def check_choice(name: str, value: object, choices: Iterable[object]) -> object:
    """Return ``value`` if it is one of ``choices``, else raise ParameterError listing them.

    Raises
    ------
    ParameterError
        ``value`` is not one of ``choices`` (the message lists them).
    """
    options = list(choices)
    if value not in options:
        raise ParameterError(name, value, "one of " + ", ".join(map(str, options)))
    return value
