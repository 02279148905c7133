"""Borrowed views (rotorcm.numba_borrow): same data, no ownership, C-contiguous only."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from rotorcm.numba_borrow import borrow


@njit
def _fill_through_view(a, value):
    v = borrow(a)
    for i in range(v.shape[0]):
        for j in range(v.shape[1]):
            v[i, j] = value * (i + 1) + j
    return v.shape[0] * v.shape[1]


@njit
def _sum_of_slices(a):
    v = borrow(a)
    return v[:2].sum() + v[2:].reshape((2, 2)).sum()


def test_view_writes_reach_the_owner():
    a = np.zeros((3, 4))
    assert _fill_through_view(a, 10.0) == 12
    assert np.array_equal(a, 10.0 * np.arange(1, 4)[:, None] + np.arange(4)[None, :])


def test_slices_and_reshape_of_a_view():
    a = np.arange(6.0)
    assert _sum_of_slices(a) == a.sum()


def test_python_fallback_is_the_array_itself():
    a = np.arange(3.0)
    assert borrow(a) is a


def test_non_contiguous_array_is_rejected_when_compiled():
    with pytest.raises(TypingError, match="C-contiguous"):
        _sum_of_slices(np.arange(12.0)[::2])
