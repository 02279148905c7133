"""Input coercion shared by the analyzer modules (raise SignalError with the reason)."""

from __future__ import annotations

import math

import numpy as np

from rotorcm.errors import SignalError

__all__ = ["as_float_array", "channel_list", "check_rate", "result_dtype"]


def result_dtype(x: np.ndarray) -> np.dtype:
    """float32 stays float32 (like scipy.signal); everything else becomes float64."""
    return np.dtype(np.float32) if x.dtype == np.float32 else np.dtype(np.float64)


def as_float_array(x: object, name: str, *, ndim: tuple[int, ...] = (1, 2),
                   min_samples: int = 1) -> np.ndarray:
    """Return ``x`` as a float array (last axis = time) or raise SignalError.

    Parameters
    ----------
    x : array_like
        Samples, shape ``(n,)`` or ``(n_channels, n)``.
    name : str
        Argument name used in messages.
    ndim : tuple of int
        Accepted numbers of dimensions.
    min_samples : int
        Minimum length of the last axis.

    Raises
    ------
    SignalError
        Not real numbers, wrong number of dimensions, too few samples, or NaN/inf samples.
    """
    arr = np.asarray(x)
    if arr.dtype.kind not in "biuf":
        msg = f"{name} must be real numbers, got dtype {arr.dtype}"
        raise SignalError(msg)
    if arr.ndim not in ndim:
        msg = f"{name} must have {' or '.join(map(str, ndim))} dimensions, got shape {arr.shape}"
        raise SignalError(msg)
    if arr.shape[-1] < min_samples:
        msg = f"{name} needs at least {min_samples} samples along the last axis, got {arr.shape}"
        raise SignalError(msg)
    if arr.dtype.kind != "f":
        arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        msg = f"{name} holds {bad} NaN/inf samples; clean or drop them before analysis"
        raise SignalError(msg)
    return arr


def check_rate(sample_rate_hz: float) -> float:
    """Return the sample rate as float if finite and > 0, else raise SignalError.

    Raises
    ------
    SignalError
        The sample rate is not finite or not > 0.
    """
    try:
        fs = float(sample_rate_hz)
    except (TypeError, ValueError):
        fs = math.nan
    if not (math.isfinite(fs) and fs > 0):
        msg = f"sample_rate_hz must be finite and > 0, got {sample_rate_hz!r}"
        raise SignalError(msg)
    return fs


def channel_list(text: str) -> tuple[str, ...]:
    """Channel names from a comma-separated parameter value (blanks dropped): ``"a, b"`` →
    ``("a", "b")``, ``""`` → ``()``."""
    return tuple(name for name in (part.strip() for part in str(text).split(",")) if name)
