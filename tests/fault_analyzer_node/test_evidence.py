"""fault_analyzer_node.evidence: line kinds, per-channel family levels, deltas, journal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.evidence import (
    EvidenceFamily,
    JournalEvidence,
    LatticeFamily,
    LineKind,
    baseline_deltas,
    comb_evidence,
    line_kind,
    spall_lattice_evidence,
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


def _lattice(rows: np.ndarray, res: float, fs: float):
    ev = spall_lattice_evidence(_spectrum(rows, res), tuple("abcde"[:rows.shape[0]]),
                                Quantity.DISPLACEMENT, shaft_hz=fs,
                                vc_hz=JIS.frequencies(fs).vc_hz, bearing=JIS,
                                floor_width_bins=41, min_snr=6.0, dynamic_range_db=60.0,
                                harmonics=20, inner_sidebands=4, ball_sidebands=2,
                                torus_max_m=3)
    return {(e.family, e.channel): e for e in ev}


def test_spall_lattice_breadth_counts_harmonics_a_waviness_does_not_fill():
    """h4: channel a holds a spall's inner-race lattice (h·BPFI + l·f_s, l = 0 and 1, at
    h = 1…12, falling as 1/h), b a ball spall's comb (2h·BSF ± FTF at h = 1…10), c the lines
    of one wavy ball of order 4 (4h·BSF: 2·BSF empty), e one inner-race waviness order
    (q·f_vc − N·f_s at three members q: single orders, no consecutive pair), d the machine's
    own lines only (shaft and VC harmonics, torus lines): breadths ≥ 10 on a and b,
    none on c, d and e; a line 70 dB under the channel's strongest (beyond the dynamic
    range) does not count."""
    rng = np.random.default_rng(15)
    res, fs = 0.25, 25.0
    fr = JIS.frequencies(fs)
    n = 40000  # 10 kHz
    rows = np.abs(rng.standard_normal((5, n)) + 1j * rng.standard_normal((5, n))) * 1e-4

    def put(r, f, a):
        rows[r, round(f / res)] = a

    for h in range(1, 13):
        for sb in (0, 1):
            put(0, h * fr.bpfi_hz + sb * fs, 1.0 / h)
    for h in range(1, 11):
        for k in (-1, 1):
            put(1, 2 * h * fr.bsf_hz + k * fr.ftf_hz, 1.0 / h)
    for h in range(1, 6):
        put(2, 4 * h * fr.bsf_hz + fr.ftf_hz, 0.5)
    for q in (1, 2, 3):
        put(4, abs(q * fr.vc_hz - 13 * fs), 0.5)
    for m in range(1, 30):
        put(3, m * fs, 1.0)
        put(3, m * fr.vc_hz, 1.0)
        put(3, m * fr.vc_hz + fs, 0.5)
    put(1, 22 * fr.bsf_hz, 10 ** (-70 / 20))  # h = 11, under the dynamic range
    lat = _lattice(rows, res, fs)
    inner, ball = LatticeFamily.INNER, LatticeFamily.BALL
    # members within 2 bins of a torus line |q·f_vc ± m·f_s| are the machine's own
    assert 10 <= lat[inner, "a"].breadth <= 12
    assert set(lat[inner, "a"].occupied) <= set(range(1, 13))
    assert lat[ball, "b"].breadth == 10
    assert lat[ball, "c"].breadth == 0 and lat[inner, "e"].breadth == 0
    assert lat[inner, "d"].breadth == 0 and lat[ball, "d"].breadth == 0
    assert lat[inner, "a"].best_level_db > 60
    assert lat[inner, "a"].null_breadth == 0 and lat[ball, "b"].null_breadth == 0


def test_spall_lattice_rules_fire_on_broad_lattices_only():
    """h4: the inner- and ball-spall rules read the breadth of their lattice on the broadest
    channel against spall_lattice_min_harmonics, and the contrast with the other lattice of the
    record: a broad inner lattice is an inner-race defect and no ball defect, a broad ball
    comb the reverse, a lattice one harmonic short of the minimum neither, nor one whose null
    lattice is as broad."""
    from fault_analyzer_node.classify import ClassifierThresholds, FaultType
    from fault_analyzer_node.evidence import LatticeEvidence, PeakEvidence
    from fault_analyzer_node.motion import Motion, MotionKind
    from fault_analyzer_node.rules import (
        DistributedEvidence,
        rule_ball_spall_comb,
        rule_inner_spall_comb,
    )

    th = ClassifierThresholds()
    n_min = th.spall_lattice_min_harmonics

    def ev(n_inner, n_ball, n_null=0):
        null = tuple((0, 1) if h <= n_null else () for h in range(1, 21))
        lat = (LatticeEvidence(LatticeFamily.INNER, "j", Quantity.DISPLACEMENT,
                               tuple((0, 1) if h <= n_inner else () for h in range(1, 21)),
                               40.0, null),
               LatticeEvidence(LatticeFamily.BALL, "j", Quantity.DISPLACEMENT,
                               tuple((1,) if h <= n_ball else () for h in range(1, 21)),
                               40.0, null))
        return DistributedEvidence(peaks=PeakEvidence(strong=(), total=1.0), shaft_hz=25.0,
                                   bearing=JIS, motion=Motion(MotionKind.QUASI_PERIODIC),
                                   lattices=lat)

    h = rule_inner_spall_comb(ev(14, 3), th)
    assert h is not None and h.type is FaultType.INNER_RACE_DEFECT and h.confidence > 0.9
    assert rule_ball_spall_comb(ev(14, 3), th) is None
    h = rule_ball_spall_comb(ev(2, 16), th)
    assert h is not None and h.type is FaultType.BALL_DEFECT and h.confidence > 0.9
    assert rule_inner_spall_comb(ev(2, 16), th) is None
    assert rule_inner_spall_comb(ev(n_min - 1, 0), th) is None
    assert rule_ball_spall_comb(ev(0, n_min - 1), th) is None
    # a line spectrum dense enough to fill the null lattice (members shifted by half a
    # sideband spacing) as broadly is no spall evidence
    assert rule_ball_spall_comb(ev(0, 12, n_null=12), th) is None
    assert rule_inner_spall_comb(ev(12, 0, n_null=12), th) is None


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
