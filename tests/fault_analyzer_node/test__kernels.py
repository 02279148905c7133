"""Numba kernels vs their NumPy twins (analyzer_naive.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node import _kernels

sys.path.insert(0, str(Path(__file__).parent))
import analyzer_naive as naive

#: kernel vs NumPy twin: `make check` also runs these with NUMBA_DISABLE_JIT=1
pytestmark = pytest.mark.twin


def test_interp_cubic_matches_lagrange_and_is_exact_for_cubics():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((2, 50))
    pos = np.sort(rng.uniform(0, 49, 40))
    out = np.empty((2, 40))
    assert _kernels.interp_cubic(x, pos, out) == 0
    assert_allclose(out, naive.interp_cubic(x, pos), atol=1e-10)
    t = np.arange(30.0)
    cubic = (0.01 * t**3 - 0.2 * t**2 + t)[None, :]
    q = np.array([0.3, 5.5, 28.7])
    out = np.empty((1, 3))
    _kernels.interp_cubic(cubic, q, out)
    assert_allclose(out[0], 0.01 * q**3 - 0.2 * q**2 + q, rtol=1e-12)
    assert _kernels.interp_cubic(cubic, np.array([-1.0]), np.empty((1, 1))) == 1  # clamped


def test_zero_one_matches_naive():
    rng = np.random.default_rng(1)
    phi = rng.standard_normal(200)
    c = np.array([0.9, 1.7, 2.3])
    k = np.empty(3)
    _kernels.zero_one_k(phi, c, 20, k)
    assert_allclose(k, naive.zero_one_k(phi, c, 20), atol=1e-9)


def _embedding(series, dim):
    return np.lib.stride_tricks.sliding_window_view(series, dim).copy()


def test_determinism_ratio_matches_naive():
    rng = np.random.default_rng(2)
    noise = _embedding(rng.standard_normal(80), 3)
    x = np.empty(80)  # logistic map: deterministic, small forecast error
    x[0] = 0.3
    for i in range(79):
        x[i + 1] = 3.9 * x[i] * (1.0 - x[i])
    logistic = _embedding(x, 3)
    for pts in (noise, logistic):
        for exclude in (0, 2, 5):
            got = _kernels.determinism_ratio(pts, exclude)
            assert got == pytest.approx(naive.determinism_ratio(pts, exclude), rel=1e-12)
    assert _kernels.determinism_ratio(noise, 2) > 0.5 > _kernels.determinism_ratio(logistic, 2)
    assert _kernels.determinism_ratio(noise, 1000) == naive.determinism_ratio(noise, 1000) == 1.0
    flat = np.ones((20, 3))
    assert _kernels.determinism_ratio(flat, 1) == naive.determinism_ratio(flat, 1) == 0.0


def test_local_linearity_matches_naive():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2 * np.pi, 40))
    curve = np.column_stack([np.cos(t), np.sin(t)]) + 1e-4 * rng.standard_normal((40, 2))
    cloud = rng.standard_normal((40, 2))
    for pts in (curve, cloud):
        out = np.empty(40)
        assert _kernels.local_linearity(pts, 6, out) == 0
        assert_allclose(out, naive.local_linearity(pts, 6), rtol=1e-9, atol=1e-12)
    out = np.empty(40)
    _kernels.local_linearity(curve, 6, out)
    assert np.median(out) < 0.05  # a smooth curve is locally one-dimensional


@pytest.mark.parametrize(("w", "step"), [(9, 3), (10, 4), (16, 16), (5, 1)])
def test_block_median_floor_matches_naive(w, step):
    rng = np.random.default_rng(4)
    a = rng.exponential(1.0, (2, 103))
    out = np.empty_like(a)
    assert _kernels.block_median_floor(a, w, step, out) == 0
    assert_allclose(out, naive.block_median_floor(a, w, step), rtol=1e-12)


@pytest.mark.parametrize("detrend", [True, False])
def test_detrend_window_matches_naive_on_overlapping_view(detrend):
    rng = np.random.default_rng(5)
    x = 3.0 + rng.standard_normal((2, 96))
    segs = np.lib.stride_tricks.sliding_window_view(x, 32, axis=1)[:, ::16]  # 50 % overlap
    w = np.hanning(32)
    out = np.empty(segs.shape)
    assert _kernels.detrend_window(segs, w, detrend, out) == 0
    assert_allclose(out, naive.detrend_window(segs, w, detrend), rtol=1e-12, atol=1e-14)


def test_rms_amplitude_matches_naive():
    rng = np.random.default_rng(6)
    spec = rng.standard_normal((3, 5, 17)) + 1j * rng.standard_normal((3, 5, 17))
    out = np.empty((3, 17))
    assert _kernels.rms_amplitude(spec, 0.25, out) == 0
    assert_allclose(out, naive.rms_amplitude(spec, 0.25), rtol=1e-12)


def test_band_kurtosis_matches_naive_and_zero_row():
    rng = np.random.default_rng(7)
    c = rng.standard_normal((4, 64)) + 1j * rng.standard_normal((4, 64))
    c[1, ::8] *= 20.0  # impulsive row: large kurtosis
    c[3] = 0.0
    out = np.empty(4)
    assert _kernels.band_kurtosis(c, out) == 0
    assert_allclose(out, naive.band_kurtosis(c), rtol=1e-12, atol=1e-15)
    assert out[3] == 0.0 and out[1] > 1.0 > abs(out[0])


@pytest.mark.parametrize("normalize", [True, False])
def test_squared_envelope_matches_naive(normalize):
    rng = np.random.default_rng(8)
    c = rng.standard_normal((3, 40)) + 1j * rng.standard_normal((3, 40))
    c[2] = 0.0
    out = np.empty((3, 40))
    assert _kernels.squared_envelope(c, 1.5, normalize, out) == 0
    assert_allclose(out, naive.squared_envelope(c, 1.5, normalize), rtol=1e-12)


def test_unit_phasors_matches_naive():
    rng = np.random.default_rng(9)
    z = rng.standard_normal((2, 30)) + 1j * rng.standard_normal((2, 30))
    z[0, :5] = 0.0
    out = np.empty_like(z)
    assert _kernels.unit_phasors(z, out) == 0
    assert_allclose(out, naive.unit_phasors(z), rtol=1e-12, atol=1e-15)
    assert_allclose(np.abs(out[:, 5:]), 1.0, rtol=1e-12)
