"""fault_analyzer_node.evidence: line kinds, per-channel family levels, deltas, journal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.evidence import (
    EvidenceFamily,
    JournalEvidence,
    LineKind,
    baseline_deltas,
    comb_evidence,
    line_kind,
)
from fault_analyzer_node.families import kinematic_lines
from fault_analyzer_node.spectra import Spectrum, Window
from rotorcm.bearings import load_preset
from rotorcm.signals import Quantity

JIS = load_preset("jis6306")


def test_line_kinds_come_from_the_kinematic_family_and_carrier():
    lines = {ln.label: ln for ln in kinematic_lines(25.0, JIS, fmax_hz=600.0, n_harmonics=4)}
    want = {"1X": LineKind.SHAFT_HARMONIC, "3X": LineKind.SHAFT_HARMONIC,
            "X/2": LineKind.SUBHARMONIC, "VC/2": LineKind.SUBHARMONIC,
            "VC": LineKind.VC_HARMONIC, "2VC": LineKind.VC_HARMONIC,
            "VC+1X": LineKind.TORUS, "2VC-2X": LineKind.TORUS,
            "BPFI": LineKind.BPFI, "BPFI-1X": LineKind.BPFI_SIDEBAND,
            "2BSF": LineKind.BALL, "2BSF+FTF": LineKind.BALL_SIDEBAND, "FTF": LineKind.FTF}
    for label, kind in want.items():
        assert line_kind(lines[label]) is kind, label
    assert lines["VC+1X"].side == 1 and lines["2VC-2X"].side == -2
    assert lines["VC/2"].carrier is not None and lines["X/2"].carrier is None
    assert line_kind(None) is LineKind.UNLABELLED


def _spectrum(rows: np.ndarray, res: float) -> Spectrum:
    return Spectrum(freq=np.arange(rows.shape[1]) * res, amplitude=rows, resolution=res,
                    n_averages=8, window=Window.HANN)


def test_comb_levels_presence_and_harmonic_decay_per_channel():
    """Channel a holds 1X…4X falling 6 dB per harmonic (3X missing), channel b noise only:
    a's shaft family has 3 members present and a decay of −6 dB per harmonic, the missing
    3X is measured at its floor level (an absence, not a stand-in); b has none present."""
    rng = np.random.default_rng(4)
    res, fs = 0.25, 25.0
    n = 4000
    rows = np.abs(rng.standard_normal((2, n)) + 1j * rng.standard_normal((2, n))) * 1e-3
    for h in (1, 2, 4):
        rows[0, round(h * fs / res)] = 1.0 * 10 ** (-6 * (h - 1) / 20)
    ev = comb_evidence(_spectrum(rows, res), ("a", "b"), Quantity.DISPLACEMENT, shaft_hz=fs,
                       vc_hz=JIS.frequencies(fs).vc_hz, bearing=JIS, floor_width_bins=41,
                       min_snr=6.0, fmax_hz=300.0, whirl_band_x=(0.35, 0.55))
    shaft = {e.channel: e for e in ev if e.family is EvidenceFamily.SHAFT_HARMONICS}
    a, b = shaft["a"], shaft["b"]
    assert [ln.present for ln in a.lines[:4]] == [True, True, False, True]
    assert a.harmonic_decay_db == pytest.approx(-6.0, abs=0.01)
    assert a.lines[2].level_db < 20 * math.log10(6.0)
    assert b.present == 0 and b.harmonic_decay_db is None
    assert {e.family for e in ev} == set(EvidenceFamily)
    assert all(e.quantity is Quantity.DISPLACEMENT for e in ev)


def test_baseline_deltas_and_journal_gap():
    d = baseline_deltas({"x": {1: 2.0, 2: 1.0}, "y": {1: 1.0}}, {"x": {1: 1.0}, "z": {1: 1.0}})
    assert [(b.channel, b.q) for b in d] == [("x", 1)]
    assert d[0].delta_db == pytest.approx(6.0206, abs=1e-3) and d[0].added == 1.0
    j = JournalEvidence(30e-6, 10e-6, 5e-6)
    assert j.gap_m == pytest.approx(25e-6) and j.ratio == pytest.approx(2.5)
    assert JournalEvidence(30e-6, 10e-6).ratio == pytest.approx(3.0)


def test_nonsynchronous_line_share_is_what_the_unbalance_does_not_own():
    """h3: the shaft harmonics and the torus |q·f_vc ± m·f_s| (m ≤ 3, the VC harmonics
    included) are the unbalance's and the healthy bearing's; a bearing line elsewhere (BPFI)
    is a fault's. A disc channel with a 1X 50 × the bearing line holds a small share of the
    line energy, a journal channel with a 1X 1.5 × the same line a large one; harmonics and
    torus lines alone hold none."""
    from fault_analyzer_node.evidence import nonsynchronous_line_share

    fs_hz, f_s = 2000.0, 25.0
    fr = JIS.frequencies(f_s)
    t = np.arange(int(8 * fs_hz)) / fs_hz
    rng = np.random.default_rng(3)

    def tone(f, a):
        return a * np.sin(2 * np.pi * f * t)

    unb = tone(f_s, 1.0) + tone(2 * f_s, 0.05) + tone(fr.vc_hz, 0.02) + tone(fr.vc_hz + f_s, 0.01)
    disc = unb + tone(fr.bpfi_hz, 0.02)
    journal = 0.03 * unb + tone(fr.bpfi_hz, 0.02)
    clean = unb
    x = np.vstack([disc, journal, clean]) + 1e-5 * rng.standard_normal((3, t.size))
    from fault_analyzer_node.spectra import amplitude_spectrum

    spec = amplitude_spectrum(x, fs_hz, nperseg=int(4 * fs_hz))
    share = nonsynchronous_line_share(spec, 3, shaft_hz=f_s, vc_hz=fr.vc_hz,
                                      floor_width_bins=61, min_snr=6.0, fmax_hz=500.0,
                                      torus_max_m=3, slip=0.02)
    assert share[2] == 0.0
    assert 0.0 < share[0] < 1e-3 < 0.1 < share[1] < 1.0
    # the BPFI line's power over the journal's line power (bin amplitudes: the Hann
    # window's scalloping loss of up to 1.4 dB per line)
    expect = 0.02**2 / (0.02**2 + 0.03**2 * (1 + 0.05**2 + 0.02**2 + 0.01**2))
    assert 0.6 * expect < share[1] < 1.4 * expect
