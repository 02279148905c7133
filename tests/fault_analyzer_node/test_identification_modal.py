"""Eigen-analysis of (M, K, B) against closed-form single-DOF-like cases and check 28."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node.identification_harmonic import IdentificationError
from fault_analyzer_node.identification_modal import modal_analysis, state_matrix
from rotorcm.errors import ParameterError


def test_isotropic_damped_oscillator_closed_form():
    """K = k I, B = c I: s = −c/2m ± i sqrt(k/m − (c/2m)²), ζ = c / (2 sqrt(km))."""
    m, k, c = 2.0, 8e5, 400.0
    r = modal_analysis(m, k * np.eye(2), c * np.eye(2))
    wd = math.sqrt(k / m - (c / (2 * m)) ** 2)
    assert_allclose(r.eigenfrequencies_hz, [wd / (2 * math.pi)] * 2, rtol=1e-9)
    assert_allclose(r.eigendampings_hz, [c / (2 * m) / (2 * math.pi)] * 2, rtol=1e-9)
    assert_allclose(r.damping_ratios, [c / (2 * math.sqrt(k * m))] * 2, rtol=1e-9)
    assert r.stable


def test_check_28_eigenvalues():
    """docs/model.md §8 check 28: −35.40 ± 145.86i and −30.92 ± 173.18i Hz, ζ 0.236 and 0.176."""
    r = modal_analysis(1.8, [[1.6e6, 2e4], [-3e4, 2.2e6]], [[800, 10], [-5, 700]])
    assert_allclose(r.eigenfrequencies_hz, [145.86, 173.18], atol=0.006)
    assert_allclose(r.eigendampings_hz, [35.40, 30.92], atol=0.006)
    assert_allclose(r.damping_ratios, [0.236, 0.176], atol=6e-4)
    assert r.eigenvalues.shape == (4,)
    # every eigenvalue satisfies det(s² M + s B + K) = 0
    kk, bb = np.array([[1.6e6, 2e4], [-3e4, 2.2e6]]), np.array([[800, 10], [-5, 700]])
    for s in r.eigenvalues:
        z = s**2 * 1.8 * np.eye(2) + s * bb + kk
        assert abs(np.linalg.det(z)) < 1e-9 * abs(s) ** 4 * 1.8**2


def test_negative_damping_is_unstable():
    """Cross-coupled stiffness beyond the damping drives a mode unstable (Re s > 0)."""
    r = modal_analysis(1.0, [[1e6, 5e5], [-5e5, 1e6]], [[10.0, 0.0], [0.0, 10.0]])
    assert not r.stable
    assert np.any(r.eigendampings_hz < 0) and np.any(r.damping_ratios < 0)


def test_overdamped_gives_real_modes():
    """ζ > 1: real eigenvalues are reported with eigenfrequency 0 and ζ = 1."""
    r = modal_analysis(1.0, np.eye(2) * 100.0, np.eye(2) * 100.0)
    assert r.eigenfrequencies_hz.size == 4
    assert_allclose(r.eigenfrequencies_hz, 0.0)
    assert_allclose(r.damping_ratios, 1.0)
    assert r.stable


def test_bad_inputs():
    with pytest.raises(ParameterError, match="mass_kg"):
        state_matrix(0.0, np.eye(2), np.eye(2))
    with pytest.raises(IdentificationError, match="2x2"):
        modal_analysis(1.0, np.eye(3), np.eye(2))
    with pytest.raises(IdentificationError, match="finite"):
        modal_analysis(1.0, [[np.nan, 0], [0, 1]], np.eye(2))
