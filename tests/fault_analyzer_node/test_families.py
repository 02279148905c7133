"""Tests of fault_analyzer_node.families: kinematic lines (docs/model.md §8) and labelling with
slip."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.families import (
    PRIORITY,
    Family,
    kinematic_lines,
    label_peaks,
    waviness_lines,
)
from fault_analyzer_node.peaks import find_peaks
from fault_analyzer_node.spectra import amplitude_spectrum
from rotorcm.bearings import load_preset

JIS = load_preset("jis6306")
SKF = load_preset("skf6205")


def _by_label(lines):
    return {ln.label: ln.freq_hz for ln in lines}


def test_line_frequencies_match_spec_ratios():
    """docs/model.md §8 checks 3 and 5: VC, BPFI, BSF, 2BSF, FTF ratios for JIS 6306."""
    d = _by_label(kinematic_lines(1.0, JIS, fmax_hz=20.0))
    assert d["VC"] == pytest.approx(3.0846154, abs=1e-6)
    assert d["BPFI"] == pytest.approx(4.9153846, abs=1e-6)
    assert d["BSF"] == pytest.approx(2.0704509, abs=1e-6)
    assert d["2BSF"] == pytest.approx(4.1409017, abs=1e-6)
    assert d["FTF"] == pytest.approx(0.3855769, abs=1e-6)
    assert d["BPFI-1X"] == pytest.approx(3.9153846, abs=1e-6)
    assert d["2BSF+FTF"] == pytest.approx(4.1409017 + 0.3855769, abs=1e-6)
    assert d["VC-1X"] == pytest.approx(2.0846154, abs=1e-6)  # docs/model.md §8 check 18
    assert d["2VC+1X"] == pytest.approx(7.1692308, abs=1e-6)
    assert d["VC/2"] == pytest.approx(3.0846154 / 2, abs=1e-6)


def test_envelope_naming_uses_bpfo():
    d = _by_label(kinematic_lines(29.95, SKF, fmax_hz=500.0, vc_label="BPFO"))
    assert d["BPFO"] == pytest.approx(3.5848 * 29.95, rel=2e-4)  # CWRU table
    assert d["BPFI"] == pytest.approx(5.4152 * 29.95, rel=2e-4)
    assert "VC" not in d


def test_waviness_lines_reproduce_spec_4_2():
    """N = 9 / N = 7 inner-race line sets of docs/model.md §4.2 (ratios to f_s)."""
    got9 = sorted(round(ln.freq_hz, 4) for ln in waviness_lines(1.0, JIS, 9, fmax_hz=10.5,
                                                               max_n=1))
    for want in (5.9154, 2.8308, 0.2538, 9.0):
        assert min(abs(np.array(got9) - want)) < 1e-3
    got7 = [ln.freq_hz for ln in waviness_lines(1.0, JIS, 7, fmax_hz=11.0)]
    for want in (3.9154, 2.2538, 5.3385, 8.4231, 10.0846, 7.0):
        assert min(abs(np.array(got7) - want)) < 1e-3
    labels = {ln.label for ln in waviness_lines(1.0, JIS, 9, fmax_hz=10.5, max_n=1)}
    assert {"9X", "9X-VC", "9X-2VC", "3VC-9X"} <= labels


def test_synthetic_spectrum_labels_with_slip_and_noise():
    """Synthetic record with 1.5 % bearing slip: every injected line gets its label."""
    fs_shaft, fs = 29.95, 12000.0
    f = SKF.frequencies(fs_shaft)
    slip = 0.985
    inject = {"1X": fs_shaft, "2X": 2 * fs_shaft, "BPFI": f.bpfi_hz * slip,
              "BPFI+1X": f.bpfi_hz * slip + fs_shaft, "BPFO": f.bpfo_hz * slip,
              "2BSF+FTF": (2 * f.bsf_hz + f.ftf_hz) * slip, "FTF": f.ftf_hz * slip}
    rng = np.random.default_rng(7)
    t = np.arange(int(10 * fs)) / fs
    x = sum(np.sin(2 * np.pi * fr * t + i) for i, fr in enumerate(inject.values()))
    x = x + 0.1 * rng.standard_normal(t.size)
    s = amplitude_spectrum(x, fs, nperseg=2**15)
    p = find_peaks(s, min_snr=20.0, fmax=500.0)
    lines = kinematic_lines(fs_shaft, SKF, fmax_hz=500.0, vc_label="BPFO")
    labels = label_peaks(p.freq, lines, resolution_hz=s.resolution, slip=0.02)
    got = dict(zip(labels, p.freq, strict=True))
    assert set(inject) <= set(got)
    for lab, fr in inject.items():
        assert abs(got[lab] - fr) < s.resolution


def test_unexplained_peak_gets_empty_label_and_priority():
    lines = kinematic_lines(10.0, JIS, fmax_hz=100.0)
    labels = label_peaks([20.0, 17.77, 30.846], lines, resolution_hz=0.05, slip=0.01)
    assert labels == ["2X", "", "VC"]
    assert PRIORITY[Family.SHAFT] < PRIORITY[Family.BPFI] == PRIORITY[Family.VC]
    # 2BPFI (324.4 Hz) is nearer than 3BPFO (322.1 Hz) to a line at 323.4 Hz
    skf = kinematic_lines(29.95, SKF, fmax_hz=700.0, vc_label="BPFO")
    assert label_peaks([323.4], skf, resolution_hz=0.1, slip=0.02) == ["2BPFI"]
