"""Tests of fault_analyzer_node.classify: confidence law, family energy, rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.classify import (
    NOISE_EXCESS_DB,
    ClassifierThresholds,
    DefectScore,
    FaultType,
    LabelledPeak,
    classify_defects,
    classify_distributed,
    confidence,
    family_energy_db,
)
from fault_analyzer_node.families import kinematic_lines
from fault_analyzer_node.motion import Motion, MotionKind
from fault_analyzer_node.spectra import Spectrum, Window
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError

TH = ClassifierThresholds()
QP, P1 = Motion(MotionKind.QUASI_PERIODIC), Motion(MotionKind.PERIODIC, 1)
JIS = load_preset("jis6306")


#: the kinematic line of each label (family, harmonic, carrier: what the rules read)
_LINES = {ln.label: ln for ln in kinematic_lines(10.0, load_preset("jis6306"), fmax_hz=2000.0,
                                                 n_harmonics=4)}


def _lp(freq_hz, amplitude, snr, label):
    """A peak as the analyzer labels it: with the kinematic line of its label (or none)."""
    return LabelledPeak(freq_hz, amplitude, snr, label, _LINES[label] if label else None)


def test_noise_excess_is_rayleigh_mean_square_over_median():
    """E[a²]/median(a)² for Rayleigh amplitudes = 1/ln 2 (1.59 dB), checked by sampling."""
    a = np.abs(np.random.default_rng(0).standard_normal((200000, 2)) @ [1, 1j])
    assert 10 * math.log10(np.mean(a**2) / np.median(a) ** 2) == pytest.approx(
        NOISE_EXCESS_DB, abs=0.05)


def test_confidence_law():
    assert confidence(0.0, 10.0, TH) == 0.0
    assert confidence(10.0, 0.0, TH) == 0.0
    assert confidence(3.0, 1.5, TH) == pytest.approx((1 - math.exp(-1)) ** 2)
    assert confidence(30.0, 30.0, TH) > 0.99
    with pytest.raises(ParameterError, match="report_confidence"):
        ClassifierThresholds(report_confidence=2.0)


def test_family_energy_of_noise_and_of_a_line():
    rng = np.random.default_rng(1)
    freq = np.arange(20000) * 0.1
    amp = np.abs(rng.standard_normal(20000) + 1j * rng.standard_normal(20000))
    spec = Spectrum(freq=freq, amplitude=amp, resolution=0.1, n_averages=1, window=Window.HANN)
    lines = [(h * 107.3, h * 107.3, f"{h}BPFO") for h in range(1, 5)]
    e0, _ = family_energy_db(spec, lines, shaft_hz=29.9, slip=0.02)
    assert e0 == pytest.approx(NOISE_EXCESS_DB, abs=1.0)
    amp2 = amp.copy()
    for h in range(1, 5):
        amp2[round(h * 107.3 * 0.995 / 0.1)] = 60.0
    e1, text = family_energy_db(Spectrum(freq=freq, amplitude=amp2, resolution=0.1,
                                         n_averages=1, window=Window.HANN),
                                lines, shaft_hz=29.9, slip=0.02)
    assert e1 > e0 + 10 and "1BPFO" in text


def test_defect_views_must_agree_for_confidence():
    o, i, b = FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT, FaultType.BALL_DEFECT
    agree = [DefectScore(v, {o: 15.0, i: 3.0, b: 2.0}) for v in ("raw", "cpw", "kurtogram")]
    # the one supporting view is the pre-whitened one: without a baseline an outer-race
    # comb that does not survive whitening is the VC response (h2, outer_whitened_excess_db)
    one = [DefectScore("raw", {o: 2.0, i: 3.0, b: 2.0}),
           DefectScore("cpw", {o: 15.0, i: 3.0, b: 2.0}),
           DefectScore("kurtogram", {o: 2.0, i: 2.5, b: 2.0})]
    h_all = classify_defects(agree, TH)
    h_one = classify_defects(one, TH)
    assert h_all[0].type is o and h_all[0].confidence > 0.9
    assert h_one[0].type is o and h_one[0].confidence < 0.35
    assert classify_defects([DefectScore("raw", {o: 1.6, i: 1.7, b: 1.5})], TH) == []


def _peaks(ratios_amps, fs=10.0):
    return [_lp(r * fs, a, 100.0, lab) for r, a, lab in ratios_amps]


def test_unbalance_rule():
    """docs/model.md §8 check 18: 1X with VC ± mX sidebands → unbalance."""
    pk = _peaks([(1.0, 1.5, "1X"), (3.0846, 2.0, "VC"), (2.0846, 0.5, "VC-1X"),
                 (4.0846, 0.5, "VC+1X")])
    h = classify_distributed(pk, shaft_hz=10.0, bearing=JIS, resolution_hz=0.05, slip=0.01,
                             motion=QP, th=TH)
    top = max(h, key=lambda x: x.confidence)
    assert top.type is FaultType.UNBALANCE and "VC+1X" in top.evidence


def test_inner_waviness_rule_finds_order_9():
    """docs/model.md §8 check 16: N = 9 lines 5.9154, 2.8308, 0.2538, 9.000 f_s."""
    pk = _peaks([(3.0846, 2.0, "VC"), (5.9154, 1.0, "BPFI+1X"), (2.8308, 0.4, ""),
                 (9.0, 0.3, "9X"), (0.2538, 0.2, "")])
    h = classify_distributed(pk, shaft_hz=10.0, bearing=JIS, resolution_hz=0.02, slip=0.0,
                             motion=QP, th=TH)
    w = [x for x in h if x.type is FaultType.INNER_RACE_WAVINESS]
    assert w and w[0].wave_order == 9


def test_healthy_vc_only_gives_no_confident_fault():
    """docs/model.md §8 check 14: perfect bearing, lines only at k·f_vc → nothing above 0.2."""
    pk = _peaks([(3.0846 * k, 1.0 / k, f"{k}VC" if k > 1 else "VC") for k in range(1, 5)])
    h = classify_distributed(pk, shaft_hz=10.0, bearing=JIS, resolution_hz=0.02, slip=0.01,
                             motion=P1, th=TH)
    assert all(x.confidence < TH.report_confidence for x in h)


def test_impulsiveness_gate_suppresses_smooth_periodic_excitation():
    """SK ≤ 0 (Gaussian or smooth periodic, e.g. VC lines at BPFO) → no defect confidence."""
    from fault_analyzer_node.classify import impulsiveness

    o, i, b = FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT, FaultType.BALL_DEFECT
    views = [DefectScore(v, {o: 15.0, i: 3.0, b: 2.0}) for v in ("raw", "cpw", "kurtogram")]
    assert impulsiveness(-1.0, TH) == 0.0 and impulsiveness(0.0, TH) == 0.0
    assert impulsiveness(1.0, TH) == pytest.approx(1 - math.exp(-1))
    assert classify_defects(views, TH, kurtosis=-0.5)[0].confidence == 0.0
    assert classify_defects(views, TH, kurtosis=10.0)[0].confidence > 0.9


def test_dynamic_range_cut_ignores_leakage_ripples():
    """Lines 80 dB below the strongest do not make a waviness hypothesis."""
    pk = _peaks([(3.0846, 1.0, "VC"), (5.9154, 1e-4, "BPFI+1X"), (2.8308, 1e-4, ""),
                 (0.2538, 1e-4, "")])
    h = classify_distributed(pk, shaft_hz=10.0, bearing=JIS, resolution_hz=0.02, slip=0.0,
                             motion=P1, th=TH)
    assert h == []


def test_cage_rate_lines_are_ball_defect_evidence():
    """A spalled ball enters the load zone once per cage turn: SES lines h·FTF score the ball
    family (Randall & Antoni 2011), not the outer (h·BPFO = 8h·FTF) or inner race."""
    from fault_analyzer_node.classify import score_defects

    rng = np.random.default_rng(2)
    fs_hz, res = 25.0, 0.1
    fr = JIS.frequencies(fs_hz)
    freq = np.arange(20000) * res
    amp = np.abs(rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size))
    for h in range(1, 5):
        amp[round(h * fr.ftf_hz / res)] = 100.0 / h
    spec = Spectrum(freq=freq, amplitude=amp, resolution=res, n_averages=1, window=Window.HANN)
    (sc,) = score_defects({"raw": spec}, shaft_hz=fs_hz, bearing=JIS, slip=0.02)
    e = sc.energy_db
    assert e[FaultType.BALL_DEFECT] > max(e[FaultType.OUTER_RACE_DEFECT],
                                          e[FaultType.INNER_RACE_DEFECT]) + 6.0
    assert "1FTF" in sc.detail[FaultType.BALL_DEFECT]


def _ball_lines(ks, fs=25.0, n=2):
    fr = JIS.frequencies(fs)
    return [_lp(fr.vc_hz, 1.0, 1000.0, "VC")] + [
        _lp(n * fr.bsf_hz + k * fr.ftf_hz, 0.2, 100.0, "") for k in ks]


def test_ball_waviness_from_a_cage_spaced_comb_without_the_yhland_pair():
    """One wavy ball orbits with the cage: lines N·BSF + k·FTF. Three at consecutive k (spacing
    exactly FTF) identify it even when the pair N·BSF ± FTF is below the floor; two lines
    2 FTF apart without the pair do not."""
    kw = {"shaft_hz": 25.0, "bearing": JIS, "resolution_hz": 0.4, "slip": 0.02,
          "motion": Motion(MotionKind.CHAOTIC), "th": TH}
    h = classify_distributed(_ball_lines([2, 3, 4]), **kw)
    top = max(h, key=lambda x: x.confidence)
    assert top.type is FaultType.BALL_WAVINESS and top.wave_order == 2
    assert "spaced by FTF" in top.evidence
    h2 = classify_distributed(_ball_lines([2, 4]), **kw)
    assert all(x.type is not FaultType.BALL_WAVINESS for x in h2)
    h3 = classify_distributed(_ball_lines([-1, 3]), **kw)
    assert any(x.type is FaultType.BALL_WAVINESS and "pair" in x.evidence for x in h3)


def test_cage_harmonics_are_not_inner_race_waviness():
    """Lines at k·FTF (k not a multiple of Nb) come from one ball or the cage. At 1500 rpm
    2, 6 and 10 FTF lie 0.6 Hz from the N = 10 lines |q f_vc − 10 f_s| (within two bins of
    0.4 Hz) but exactly on the cage harmonics: the nearer family explains them."""
    fs = 25.0
    fr = JIS.frequencies(fs)
    pk = [_lp(fr.vc_hz, 1.0, 1000.0, "VC")] + [
        _lp(k * fr.ftf_hz, 0.2, 100.0, "") for k in (2, 6, 10)]
    kw = {"shaft_hz": fs, "bearing": JIS, "resolution_hz": 0.4167, "slip": 0.02,
          "motion": QP, "th": TH}
    assert all(x.type is not FaultType.INNER_RACE_WAVINESS
               for x in classify_distributed(pk, **kw))
    # the same lines placed on the N = 10 family are inner-race waviness
    f10 = [abs(q * fr.vc_hz - 10 * fs) for q in (1, 2, 3, 4)]
    pk10 = pk[:1] + [_lp(f, 0.2, 100.0, "") for f in f10]
    w = [x for x in classify_distributed(pk10, **kw) if x.type is FaultType.INNER_RACE_WAVINESS]
    assert w and w[0].wave_order == 10


def test_journal_excursion_is_the_orbit_radius_from_the_housing_centre():
    """A journal circling at 30 µm about a centre sagged by 40 µm reaches 70 µm (quantile
    over the record); odd pairs and unknown channels are errors."""
    from fault_analyzer_node.classify import journal_excursion_m
    from rotorcm.errors import SignalError

    t = np.linspace(0, 1, 10001)
    x = 30e-6 * np.cos(2 * np.pi * 7 * t)
    y = -40e-6 + 30e-6 * np.sin(2 * np.pi * 7 * t)
    names = ("jx", "jy", "disc")
    samples = np.vstack([x, y, 100e-6 * np.ones_like(t)])
    assert journal_excursion_m(samples, names, ("jx", "jy"), quantile=1.0) == pytest.approx(
        70e-6, rel=1e-4)
    assert 60e-6 < journal_excursion_m(samples, names, ("jx", "jy")) <= 70e-6
    with pytest.raises(SignalError, match="pairs"):
        journal_excursion_m(samples, names, ("jx",))
    with pytest.raises(SignalError, match="journal_r_x"):
        journal_excursion_m(samples, names, ("journal_r_x", "jy"))


def _unbalance_dominant_peaks(fs=50.0):
    fr = JIS.frequencies(fs)
    return [_lp(fs, 10.0, 1e4, "1X"), _lp(fr.vc_hz, 0.3, 300.0, "VC"),
            _lp(fr.vc_hz + fs, 0.2, 200.0, "VC+1X"),
            _lp(2 * fs, 2.0, 2000.0, "2X")]


def test_clearance_is_judged_geometrically_when_the_journal_excursion_is_measured():
    """1X 30 dB above VC is the docs/model.md §4.4 clearance signature, but a large unbalance at
    speed
    gives it too. With the journal excursion measured: within 2 γ0 it is unbalance (no
    clearance hypothesis); beyond, excessive clearance ranks first even when 1X does not
    dominate VC. Without the measurement a dominant 1X alone is unbalance (it is shared by
    both causes); the nonlinear signs of a loose bearing (a subharmonic, irregular motion)
    make the spectral clearance hypothesis and rank it first."""
    kw = {"shaft_hz": 50.0, "bearing": JIS, "resolution_hz": 0.4, "slip": 0.02,
          "motion": QP, "th": TH}
    gap = JIS.radial_gap_m
    spectral = {h.type: h.confidence for h in classify_distributed(_unbalance_dominant_peaks(),
                                                                    **kw)}
    assert FaultType.EXCESSIVE_CLEARANCE not in spectral
    assert spectral[FaultType.UNBALANCE] > 0.9
    half = _lp(25.0, 2.0, 2000.0, "X/2")
    nonlinear = {h.type: h.confidence for h in classify_distributed(
        [*_unbalance_dominant_peaks(), half], **{**kw, "motion": Motion(MotionKind.PERIODIC, 2)})}
    assert max(nonlinear, key=nonlinear.get) is FaultType.EXCESSIVE_CLEARANCE
    nominal = {h.type: h.confidence for h in classify_distributed(
        _unbalance_dominant_peaks(), journal_excursion_m=1.45 * gap, **kw)}
    assert FaultType.EXCESSIVE_CLEARANCE not in nominal
    assert nominal[FaultType.UNBALANCE] > 0.9
    fr = JIS.frequencies(50.0)
    weak_1x = [_lp(50.0, 0.5, 500.0, "1X"), _lp(fr.vc_hz, 1.0, 1000.0, "VC")]
    loose = classify_distributed(weak_1x, journal_excursion_m=2.5 * gap, **kw)
    top = max(loose, key=lambda h: h.confidence)
    assert top.type is FaultType.EXCESSIVE_CLEARANCE and top.confidence > 0.5
    assert "2.50 × the nominal gap" in top.evidence


def test_single_ball_comb_lines_are_not_inner_race_waviness():
    """A spalled ball gives lines |2BSF + k·FTF| for many k. At 1800 rpm (0.5 Hz bins) four
    of them lie within 2 bins of the N = 3 lines |q f_vc ∓ 3 f_s| (the simulated ball spall
    was called inner-race waviness 0.91): they are nearer to the ball comb, so they are ball
    lines; the same number of lines on the N = 3 family is inner-race waviness."""
    fs, res = 30.0, 0.5
    fr = JIS.frequencies(fs)
    comb = [abs(2 * fr.bsf_hz + k * fr.ftf_hz) for k in (-19, -11, -27, 13)]
    q = np.arange(1, 5)
    f3 = np.concatenate([np.abs(q * fr.vc_hz - 3 * fs), q * fr.vc_hz + 3 * fs])
    assert all(0.3 * res < np.min(np.abs(f3 - f)) <= 2 * res for f in comb)  # the premise
    kw = {"shaft_hz": fs, "bearing": JIS, "resolution_hz": res, "slip": 0.02,
          "motion": QP, "th": TH}
    vc = [_lp(fr.vc_hz, 1.0, 1000.0, "VC")]
    h = classify_distributed(vc + [_lp(f, 0.2, 100.0, "") for f in comb], **kw)
    assert all(x.type is not FaultType.INNER_RACE_WAVINESS for x in h)
    on3 = [f3[np.argmin(np.abs(f3 - f))] for f in comb]
    w = [x for x in classify_distributed(vc + [_lp(f, 0.2, 100.0, "") for f in on3],
                                         **kw) if x.type is FaultType.INNER_RACE_WAVINESS]
    assert w and w[0].wave_order == 3


@pytest.mark.parametrize("freq, name", [(83.46, "4VC−9X"), (6.35, "3VC−9X"), (302.1, "VC+9X"),
                                        (70.77, "9X−2VC")])
def test_waviness_evidence_names_the_combination(freq, name):
    """Unlabelled lines of the inner-race waviness evidence are named |q·VC ∓ N·X| (JIS 6306,
    1500 rpm: f_vc = 77.115 Hz, N = 9)."""
    from fault_analyzer_node.rules import combination_name

    assert combination_name(freq, 77.115, 25.0, 9) == name


def _torus(fs: float, amps: dict[int, float]):
    """1X + VC + the torus lines |q·f_vc − m·f_s| (q = 1, 2) of amplitude ``amps[m]``."""
    fr = JIS.frequencies(fs)
    pk = [_lp(fs, 2.0, 1e4, "1X"), _lp(fr.vc_hz, 2.0, 1e4, "VC")]
    for m, a in amps.items():
        pk += [_lp(abs(q * fr.vc_hz - m * fs), a, 300.0, "") for q in (1, 2)]
    return pk


@pytest.mark.parametrize(("amps", "wavy"), [
    # an unbalance torus filling every order alike: order 12 is one of many
    ({m: 0.1 for m in range(1, 17)}, False),
    # the unbalance's own orders m ≤ 3, and order 12 with its rotating-load sidebands 11
    # and 13, standing 11 dB over orders 8 and 16 (h7: beyond the sideband reach)
    ({1: 0.1, 2: 0.1, 3: 0.1, 8: 0.02, 11: 0.05, 12: 0.1, 13: 0.05, 16: 0.02}, True),
])
def test_inner_waviness_beside_unbalance_must_stand_out_of_the_torus(amps, wavy):
    """With a 1X line every order m of |q·f_vc − m·f_s| is a combination tone of the
    unbalance torus, and the rotating load puts an order's own sidebands on orders N ± m,
    m ≤ 3: only an order standing out of the orders N ± 4 beyond them is a race pattern
    (h7; N ± 1 before, which held the order's own sidebands)."""
    h = classify_distributed(_torus(16.667, amps), shaft_hz=16.667, bearing=JIS,
                             resolution_hz=0.1, slip=0.0, motion=QP, th=TH)
    w = [x for x in h if x.type is FaultType.INNER_RACE_WAVINESS]
    assert w, "the torus lines must be scored"
    assert (w[0].confidence >= TH.report_confidence) is wavy, w[0]
    assert "orders N ± 4" in w[0].evidence or "within the reach" in w[0].evidence
    if wavy:
        assert w[0].wave_order == 12, w[0]


def test_lines_of_the_healthy_baseline_are_no_waviness_evidence():
    """Four lines on the N = 5 inner-race family |q f_vc ∓ 5 f_s| beside a VC line: alone
    they are inner-race waviness; when the healthy baseline of the machine holds the same
    lines (as orders) at the same level they are its own lines and no evidence; raised by
    more than 6 dB they are evidence again."""
    fs, res = 30.0, 0.25
    fr = JIS.frequencies(fs)
    q = np.arange(1, 5)
    f5 = np.abs(q * fr.vc_hz - 5 * fs)
    kw = {"shaft_hz": fs, "bearing": JIS, "resolution_hz": res, "slip": 0.02,
          "motion": QP, "th": TH}
    peaks = [_lp(fr.vc_hz, 1.0, 1000.0, "VC")] + [
        _lp(float(f), 0.2, 100.0, "") for f in f5]

    def inner(baseline_lines):
        return [h for h in classify_distributed(peaks, baseline_lines=baseline_lines, **kw)
                if h.type is FaultType.INNER_RACE_WAVINESS]
    assert inner(()) and inner(())[0].wave_order == 5
    same = [(float(f) / fs, 0.2) for f in f5]
    assert not inner(same)
    quieter = [(float(f) / fs, 0.05) for f in f5]  # the lines rose 12 dB since
    assert inner(quieter) and inner(quieter)[0].wave_order == 5


def test_envelope_family_must_rise_over_the_healthy_baseline():
    """BPFO is f_vc: a healthy loaded bearing's balls strike the load zone at that rate, so
    its envelope shows the outer-race family too. With the healthy machine's family energies
    as baseline only a rise counts: the same energy gives no defect, +16 dB does."""
    def scores(outer_db):
        e = {FaultType.OUTER_RACE_DEFECT: outer_db, FaultType.INNER_RACE_DEFECT: 2.0,
             FaultType.BALL_DEFECT: 2.0}
        return [DefectScore(view=v, energy_db=dict(e)) for v in ("raw", "cpw", "kurtogram")]

    healthy = {v: {"outer_race_defect": 14.0, "inner_race_defect": 2.0, "ball_defect": 2.0}
               for v in ("raw", "cpw", "kurtogram")}
    alone = classify_defects(scores(14.0), TH, kurtosis=5.0)
    assert alone and alone[0].type is FaultType.OUTER_RACE_DEFECT and alone[0].confidence > 0.9
    assert all(h.type is not FaultType.OUTER_RACE_DEFECT
               for h in classify_defects(scores(14.0), TH, kurtosis=5.0, baseline_db=healthy))
    risen = classify_defects(scores(30.0), TH, kurtosis=5.0, baseline_db=healthy)
    assert risen and risen[0].type is FaultType.OUTER_RACE_DEFECT and risen[0].confidence > 0.9


def test_lines_two_defect_families_predict_are_evidence_for_neither():
    """SKF 6205: 3·BPFO (10.75 X) and 2·BPFI (10.83 X) lie within the slip bands of each
    other. A line there cannot tell the outer race from the inner race, so it raises neither
    family; the inner race's own lines (1, 3, 4·BPFI) then stand out against the outer race
    (before, the shared line alone gave the outer family +12.6 dB)."""
    from fault_analyzer_node.classify import score_defects

    skf = load_preset("skf6205")
    rng = np.random.default_rng(5)
    fs_hz, res = 29.95, 0.1
    fr = skf.frequencies(fs_hz)
    freq = np.arange(20000) * res
    noise = np.abs(rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size))

    def scores(harmonics):
        amp = noise.copy()
        for h in harmonics:
            amp[round(h * fr.bpfi_hz / res)] = 100.0
        spec = Spectrum(freq=freq, amplitude=amp, resolution=res, n_averages=1,
                        window=Window.HANN)
        (sc,) = score_defects({"raw": spec}, shaft_hz=fs_hz, bearing=skf, slip=0.02)
        return sc.energy_db

    o, i = FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT
    shared = scores([2])  # 2·BPFI only: inside the 3·BPFO band too
    assert shared[o] == pytest.approx(NOISE_EXCESS_DB, abs=1.5)
    assert shared[i] == pytest.approx(NOISE_EXCESS_DB, abs=1.5)
    full = scores([1, 2, 3, 4])
    assert full[i] > full[o] + 10.0
    assert full[o] == pytest.approx(NOISE_EXCESS_DB, abs=1.5)


def test_defect_hypotheses_carry_the_impact_certainty_of_the_record():
    """h4: with the ball count, each localized-defect hypothesis carries the certainty that
    the record shows impacts (SK beyond the 2·Nb − 2 of a smooth modulation), and says so."""
    from fault_analyzer_node.impulsive import Impulsiveness
    from rotorcm.signals import Quantity

    o, i, b = FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT, FaultType.BALL_DEFECT
    views = [DefectScore(v, {o: 3.0, i: 15.0, b: 8.0}, comb_count={o: 1, i: 4, b: 2})
             for v in ("raw", "cpw", "kurtogram")]

    def imp(sk):
        return Impulsiveness(Quantity.ACCELERATION, sk, 2 * sk, 20.0, (1e3, 3e3))

    hard = classify_defects(views, TH, impulsive=imp(118.0), n_balls=9)
    assert hard and all(h.impacts > 0.99 for h in hard)
    assert "impacts certain to" in hard[0].evidence
    soft = classify_defects(views, TH, impulsive=imp(10.0), n_balls=9)
    assert soft and all(h.impacts == 0.0 for h in soft)
    assert all(h.impacts == 0.0 for h in classify_defects(views, TH, impulsive=imp(118.0)))


def _healthy_vc_and_spall_records(fs=20000.0, f_s=25.0, duration_s=4.0, seed=5):
    """Two accelerometer records of a JIS 6306 at 1500 rpm (seeded): the VC response of a
    healthy bearing (harmonics k·f_vc = k·BPFO falling 6 dB each, a 1X line, 1 % noise), and
    an outer-race spall (a 3 kHz resonance struck at BPFO with the 1 % ball-to-ball jitter
    of the balls' random slip, 5 % noise)."""
    fr = JIS.frequencies(f_s)
    n = int(duration_s * fs)
    t = np.arange(n) / fs
    rng = np.random.default_rng(seed)
    x_h = sum(0.5**k * np.cos(2 * np.pi * k * fr.vc_hz * t + rng.uniform(0, 2 * np.pi))
              for k in range(1, 30)) + 0.3 * np.cos(2 * np.pi * f_s * t)
    x_h = x_h + 0.01 * np.std(x_h) * rng.standard_normal(n)
    tau = 1.0 / fr.bpfo_hz
    strikes = np.cumsum(tau * (1.0 + 0.01 * rng.standard_normal(int(duration_s / tau))))
    x_s = np.zeros(n)
    for t0 in strikes[strikes < duration_s - 0.01]:
        k0 = int(np.ceil(t0 * fs))
        d = t[k0:k0 + int(0.01 * fs)] - t0
        x_s[k0:k0 + d.size] += np.exp(-600.0 * d) * np.sin(2 * np.pi * 3000.0 * d)
    x_s = x_s + 0.05 * np.std(x_s) * rng.standard_normal(n)
    return fr, x_h, x_s


def test_outer_comb_of_the_vc_response_does_not_survive_prewhitening():
    """h2: the BPFO = f_vc envelope comb of a healthy bearing's VC lines is strong in the raw
    view and at the noise expectation after cepstral pre-whitening; a spall's broadband,
    slip-jittered impacts keep their comb there (outer_whitened_excess_db)."""
    from fault_analyzer_node.classify import score_defects, whitened_outer_excess_db
    from fault_analyzer_node.envelope import envelope_views
    from fault_analyzer_node.impulsive import measure_impulsiveness
    from rotorcm.signals import Quantity

    fs, f_s = 20000.0, 25.0
    fr, x_h, x_s = _healthy_vc_and_spall_records(fs, f_s)
    o = FaultType.OUTER_RACE_DEFECT
    out = {}
    for name, x in (("healthy", x_h), ("spall", x_s)):
        views, kg = envelope_views(x, fs, min_bandwidth_hz=9 * fr.bpfi_hz)
        scores = score_defects(views, shaft_hz=f_s, bearing=JIS, slip=0.02)
        imp = measure_impulsiveness(x, fs, quantity=Quantity.ACCELERATION, kurtogram=kg)
        out[name] = (scores, whitened_outer_excess_db(scores),
                     classify_defects(scores, TH, impulsive=imp, n_balls=JIS.n_balls))
    h_scores, h_white, h_hyps = out["healthy"]
    raw = next(s for s in h_scores if s.view == "raw")
    assert raw.energy_db[o] > 30.0  # the raw view alone sees a strong BPFO comb
    assert h_white < 3.0 < TH.outer_whitened_excess_db
    assert all(h.confidence < TH.report_confidence for h in h_hyps if h.type is o)
    _, s_white, s_hyps = out["spall"]
    assert s_white > 2 * TH.outer_whitened_excess_db
    assert s_hyps[0].type is o and s_hyps[0].confidence > 0.9
    assert "survives pre-whitening" in s_hyps[0].evidence


def test_outer_defect_without_baseline_needs_the_whitened_comb_or_proven_impacts():
    """h2: the envelope figures of a simulated healthy JIS 6306 at 1467 rpm (accelerometer,
    no baseline; benchmark seed 1616222951 #5: raw +42 dB, cpw +1.5 dB, kurtogram +22.5 dB,
    a 3-harmonic comb, SK 1.54) were an outer-race defect of 0.52; they are the VC response.
    A baseline, a comb that survives whitening or SK beyond 2·Nb − 2 restore the call."""
    from fault_analyzer_node.impulsive import Impulsiveness
    from rotorcm.signals import Quantity

    o, i, b = FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT, FaultType.BALL_DEFECT

    def views(cpw_outer):
        e = {"raw": {o: 42.0, i: 36.6, b: 1.5}, "cpw": {o: cpw_outer, i: 1.6, b: 1.9},
             "kurtogram": {o: 22.5, i: 5.0, b: 1.6}}
        return [DefectScore(v, e[v], comb_count={o: 3, i: 2, b: 0}) for v in e]

    def imp(sk):
        return Impulsiveness(Quantity.ACCELERATION, sk, 2.29, 5.1, (1250.0, 2500.0))

    def outer(hyps):
        return max((h.confidence for h in hyps if h.type is o), default=0.0)

    healthy = classify_defects(views(1.5), TH, impulsive=imp(1.54), n_balls=8)
    assert outer(healthy) < TH.report_confidence
    assert "does not survive pre-whitening" in next(h for h in healthy if h.type is o).evidence
    whitened = classify_defects(views(1.59 + TH.outer_whitened_excess_db + 1.0), TH,
                                impulsive=imp(1.54), n_balls=8)
    assert outer(whitened) > 0.5
    impacts = classify_defects(views(1.5), TH, impulsive=imp(60.0), n_balls=8)
    # SK 60 over the bound 14: impacts certain to 0.96 (two views of three agree: ≈ 2/3)
    assert outer(impacts) > 0.6
    base = {v: {o.value: 0.0, i.value: 0.0, b.value: 0.0} for v in ("raw", "cpw", "kurtogram")}
    with_base = classify_defects(views(1.5), TH, impulsive=imp(1.54), n_balls=8,
                                 baseline_db=base)
    assert outer(with_base) > 0.5  # risen over the healthy baseline: the baseline decides
