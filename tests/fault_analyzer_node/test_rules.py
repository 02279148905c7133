"""fault_analyzer_node.rules: rules as data, the docs table, the one arbitration."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from fault_analyzer_node.classify import (
    ClassifierThresholds,
    FaultType,
    Hypothesis,
    LabelledPeak,
    classify_distributed,
    thresholds_table,
)
from fault_analyzer_node.families import kinematic_lines
from fault_analyzer_node.motion import Motion, MotionKind
from fault_analyzer_node.rules import RULES, arbitrate
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError
from rotorcm.paths import repo_root

TH = ClassifierThresholds()
DOCS = (repo_root() / "docs" / "classification.md").read_text(encoding="utf-8")


def test_docs_rules_table_is_the_thresholds_data():
    """The constants table of docs/classification.md is the ClassifierThresholds data: every
    field, its default and its physical reason; a changed default or reason fails here."""
    m = re.search(r"<!-- rules-table:start -->\n(.*?)\n<!-- rules-table:end -->", DOCS, re.S)
    assert m, "rules table markers missing in docs/classification.md"
    assert m.group(1).strip() == thresholds_table()
    for f in dataclasses.fields(ClassifierThresholds):
        assert f.metadata.get("reason", "").endswith("."), f.name


def test_whirl_band_is_one_constant_everywhere_in_the_docs():
    """The issue found 0.35–0.5X in the docs against 0.55X in the code: every band the docs
    quote is the rules' whirl_band_x."""
    lo, hi = TH.whirl_band_x
    quoted = re.findall(r"(0\.\d+)\s*–\s*(0\.\d+)\s*X", DOCS)
    assert quoted, "the docs quote the whirl band"
    assert {(float(a), float(b)) for a, b in quoted} == {(lo, hi)}


def test_every_fault_type_has_one_rule_row():
    """One rule per fault type: RULES holds each distributed type once, and the docs' rules
    table names the function of every rule."""
    types = [r.fault_type for r in RULES]
    assert len(types) == len(set(types))
    for rule in RULES:
        row = next(ln for ln in DOCS.splitlines() if ln.startswith(f"| `{rule.fault_type.value}`"))
        assert f"`{rule.score.__name__}`" in row
    rows = [ln for ln in DOCS.splitlines() if ln.startswith("| `") and "` | `" in ln]
    named = " ".join(rows)
    for t in FaultType:
        if t is not FaultType.HEALTHY:
            assert t.value.split("_")[0] in named, t


def test_thresholds_are_validated():
    with pytest.raises(ParameterError, match="whirl_band_x"):
        ClassifierThresholds(whirl_band_x=(0.6, 0.5))
    with pytest.raises(ParameterError, match="yield_to_amplifier"):
        ClassifierThresholds(yield_to_amplifier=1.5)


def _h(t: FaultType, c: float, *, measured: bool = False) -> Hypothesis:
    return Hypothesis(t, c, 0.5, "x", measured=measured)


def test_arbitration_loose_bearing_before_inferred_unbalance_not_measured():
    """A loose bearing amplifies the 1X response: an unbalance inferred from lines yields
    half the clearance score; a measured eccentricity (force balance) does not yield."""
    u, c = FaultType.UNBALANCE, FaultType.EXCESSIVE_CLEARANCE
    inferred = {h.type: h.confidence for h in arbitrate([[_h(u, 0.9), _h(c, 0.8)]], TH)}
    assert inferred[u] == pytest.approx(0.9 * (1 - 0.5 * 0.8))
    measured = {h.type: h.confidence
                for h in arbitrate([[_h(u, 0.9, measured=True), _h(c, 0.8)]], TH)}
    assert measured[u] == pytest.approx(0.9)
    whirl = {h.type: h.confidence
             for h in arbitrate([[_h(u, 0.9), _h(FaultType.FLUID_FILM_WHIRL, 0.6)]], TH)}
    assert whirl[u] == pytest.approx(0.9 * 0.7)


def test_arbitration_over_records_defects_and_last_resort():
    """Per type the best record; waviness yields to impacts; outer waviness to any other
    fault; below report_confidence nothing is reported."""
    iw, od, ow = (FaultType.INNER_RACE_WAVINESS, FaultType.OUTER_RACE_DEFECT,
                  FaultType.OUTER_RACE_WAVINESS)
    out = arbitrate([[_h(iw, 0.5)], [_h(iw, 0.9), _h(od, 0.6)], [_h(ow, 0.95)]], TH)
    by = {h.type: h.confidence for h in out}
    assert by[iw] == pytest.approx(0.9 * 0.4)
    assert by[ow] == pytest.approx(0.95 * (1 - 0.6))
    assert [h.type for h in out] == [od, ow, iw]
    assert arbitrate([[_h(iw, 0.19)]], TH) == []
    assert arbitrate([[_h(iw, 0.19)]], TH, keep_all=True)


def test_rules_read_the_matched_lines_not_the_labels():
    """Blank display labels change nothing (the rules read the matched kinematic line); with
    the lines removed the same labels carry no evidence (so no rule parses them)."""
    jis = load_preset("jis6306")
    fs = 25.0
    fr = jis.frequencies(fs)
    lines = {ln.label: ln for ln in kinematic_lines(fs, jis, fmax_hz=500.0, n_harmonics=4)}
    spec = [(fs, 3.0, "1X"), (fr.vc_hz, 2.0, "VC"), (fr.vc_hz + fs, 0.5, "VC+1X"),
            (fr.vc_hz - fs, 0.5, "VC-1X"), (fs / 2, 1.0, "X/2")]
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.1, "slip": 0.02,
          "motion": Motion(MotionKind.PERIODIC, 2), "th": TH}

    def run(label: bool, line: bool):
        return [(h.type, round(h.confidence, 6)) for h in classify_distributed(
            [LabelledPeak(f, a, 1e3, lab if label else "", lines[lab] if line else None)
             for f, a, lab in spec], **kw)]

    with_labels = run(True, True)
    assert {t for t, _ in with_labels} >= {FaultType.UNBALANCE, FaultType.EXCESSIVE_CLEARANCE}
    assert run(False, True) == with_labels
    assert FaultType.UNBALANCE not in {t for t, _ in run(True, False)}


def _lines_at(fs: float):
    jis = load_preset("jis6306")
    return jis, jis.frequencies(fs), {ln.label: ln for ln in kinematic_lines(
        fs, jis, fmax_hz=800.0, n_harmonics=4)}


def test_torus_orders_without_a_1x_line_are_no_inner_race_waviness():
    """Lines of orders 3, 4 and 5 of |q·f_vc − m·f_s| alike and no detectable 1X (a loose
    bearing's mixing, a sub-threshold residual unbalance): no order stands out, so none is a
    race pattern; order 4 alone 14 dB above its neighbours is one."""
    fs = 16.667
    jis, fr, lines = _lines_at(fs)
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.1, "slip": 0.0,
          "motion": Motion(MotionKind.QUASI_PERIODIC), "th": TH}

    def peaks(amps):
        pk = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])]
        for m, a in amps.items():
            pk += [LabelledPeak(abs(q * fr.vc_hz - m * fs), a, 300.0, "") for q in (1, 2, 3)]
        return pk

    def inner(amps):
        return [h for h in classify_distributed(peaks(amps), **kw)
                if h.type is FaultType.INNER_RACE_WAVINESS and h.confidence >= 0.2]

    assert not inner({3: 0.1, 4: 0.1, 5: 0.1})
    found = inner({3: 0.02, 4: 0.1, 5: 0.02})
    assert found and found[0].wave_order == 4


def test_subharmonic_lines_are_no_waviness_evidence():
    """A line matched as a sub-harmonic (period doubling of a loose contact) is explained as
    such, even where it lies on an inner-race family: with it one of two lines, no waviness
    (JIS 6306 at 10 Hz, order 9: 2.8308 and 5.9154 f_s)."""
    fs = 10.0
    jis, fr, lines = _lines_at(fs)
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.02, "slip": 0.0,
          "motion": Motion(MotionKind.QUASI_PERIODIC), "th": TH}
    base = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"]),
            LabelledPeak(2.8308 * fs, 0.3, 300.0, "")]
    as_line = [*base, LabelledPeak(5.9154 * fs, 0.3, 300.0, "")]
    as_sub = [*base, LabelledPeak(5.9154 * fs, 0.3, 300.0, "3VC/2", lines["3VC/2"])]

    def inner(pk):
        return [h for h in classify_distributed(pk, **kw)
                if h.type is FaultType.INNER_RACE_WAVINESS]
    assert inner(as_line) and inner(as_line)[0].wave_order == 9
    assert not inner(as_sub)


def test_outer_waviness_yields_to_a_measured_unbalance_by_its_load_share():
    """The VC response is the balls rolling through the load zone: a measured unbalance whose
    rotating force is 0.3 of the static bearing load explains 0.3 of a changed VC response;
    an unbalance inferred from lines (load unknown) explains all of it, as before."""
    ow, u = FaultType.OUTER_RACE_WAVINESS, FaultType.UNBALANCE
    measured = Hypothesis(u, 1.0, 0.5, "x", measured=True, vc_share=0.3)
    by = {h.type: h.confidence for h in arbitrate([[measured, _h(ow, 0.9)]], TH)}
    assert by[ow] == pytest.approx(0.9 * 0.7)
    assert ow not in {h.type for h in arbitrate([[_h(u, 1.0), _h(ow, 0.9)]], TH)}
    from fault_analyzer_node.evidence import PeakEvidence
    from fault_analyzer_node.rules import DistributedEvidence, rule_unbalance

    jis, _, lines = _lines_at(30.0)
    pe = PeakEvidence(strong=(LabelledPeak(30.0, 1.0, 1e3, "1X", lines["1X"]),), total=1.0,
                      a1x=1.0, snr_1x=1e3, torus=(LabelledPeak(30.0, 1.0, 1e3, "1X",
                                                               lines["1X"]),))
    ev = DistributedEvidence(peaks=pe, shaft_hz=30.0, bearing=jis,
                             motion=Motion(MotionKind.PERIODIC, 1), eccentricity_m=50e-6,
                             unbalance_load_ratio=0.3)
    h = rule_unbalance(ev, TH)
    assert h is not None and h.measured and h.vc_share == pytest.approx(0.3)
    assert rule_unbalance(dataclasses.replace(ev, unbalance_load_ratio=2.5), TH).vc_share == 1.0


def test_waviness_yields_to_proven_impacts_not_only_to_the_defect_score():
    """h4: a spectral kurtosis beyond any smooth modulation's (2·Nb − 2) proves impacts,
    which no waviness makes: ball and inner-race waviness yield to that certainty even when
    the envelope views disagree on which family the impacts belong to (a simulated ball
    spall read SK 118 with its ball family at 0.35 and was called ball waviness 0.65)."""
    from fault_analyzer_node.classify import impact_certainty, smooth_modulation_sk

    assert smooth_modulation_sk(9) == 16.0
    assert impact_certainty(16.0, 9, TH) == 0.0 and impact_certainty(3.0, 9, TH) == 0.0
    assert impact_certainty(32.0, 9, TH) == pytest.approx(1 - math.exp(-1.0))
    assert impact_certainty(118.0, 9, TH) > 0.99
    bw, bd = FaultType.BALL_WAVINESS, FaultType.BALL_DEFECT
    defect = Hypothesis(bd, 0.35, 0.5, "x", impacts=impact_certainty(118.0, 9, TH))
    out = arbitrate([[Hypothesis(bw, 1.0, 0.5, "y"), defect]], TH)
    assert [h.type for h in out] == [bd]
    # without proven impacts (SK at the smooth bound) the waviness yields the defect score
    smooth = Hypothesis(bd, 0.35, 0.5, "x", impacts=impact_certainty(16.0, 9, TH))
    by = {h.type: h.confidence for h in arbitrate([[Hypothesis(bw, 1.0, 0.5, "y"), smooth]],
                                                   TH)}
    assert by[bw] == pytest.approx(0.65) and by[bd] == pytest.approx(0.35)
    with pytest.raises(ParameterError, match="impact_certainty_scale"):
        ClassifierThresholds(impact_certainty_scale=0.0)


def test_ball_spall_comb_is_broad_and_slowly_falling_a_waviness_comb_is_not():
    """h4: a ball spall meets either race once per spin, a pulse train at 2·BSF whose comb
    reaches 4·BSF (and beyond) at a similar level, each with the cage sidebands; ball
    waviness of order 4 puts its comb at 4·BSF alone, and an N = 2 waviness at 2·BSF with a
    4·BSF product 12 dB below it: neither is a spall (simulated JIS 6306 at 1500 rpm, noise
    free: spall 2/4/6·BSF at 56/38–42/50 dB over the floor, 1/3/5·BSF at the floor)."""
    fs = 25.0
    jis, fr, lines = _lines_at(fs)
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.05, "slip": 0.0,
          "motion": Motion(MotionKind.QUASI_PERIODIC), "th": TH}
    vc = LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])

    def comb(order, amp):
        return [LabelledPeak(order * fr.bsf_hz + k * fr.ftf_hz, amp, 300.0, "")
                for k in (-2, -1, 0, 1, 2)]

    def calls(peaks):
        return {h.type: h.confidence for h in classify_distributed([vc, *peaks], **kw)}

    spall = calls(comb(2, 0.1) + comb(4, 0.08) + comb(6, 0.07))
    assert spall[FaultType.BALL_DEFECT] > 0.8
    assert spall[FaultType.BALL_DEFECT] > spall[FaultType.BALL_WAVINESS]  # it yields
    wavy4 = calls(comb(4, 0.1))
    assert FaultType.BALL_DEFECT not in wavy4 and wavy4[FaultType.BALL_WAVINESS] > 0.5
    wavy2 = calls(comb(2, 0.1) + comb(4, 0.025))
    assert FaultType.BALL_DEFECT not in wavy2 and wavy2[FaultType.BALL_WAVINESS] > 0.5


def test_ball_spall_comb_serves_only_runs_without_an_envelope():
    """Where an envelope analysis runs (velocity or accelerometer), its impacts judge the
    localized defect: the line-spectrum comb rule stays silent (an inner spall's dense lines
    can fill a ball comb)."""
    from fault_analyzer_node.rules import DistributedEvidence, peak_evidence, rule_ball_spall_comb

    fs = 25.0
    jis, fr, lines = _lines_at(fs)
    peaks = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])] + [
        LabelledPeak(o * fr.bsf_hz + k * fr.ftf_hz, a, 300.0, "")
        for o, a in ((2, 0.1), (4, 0.08)) for k in (-2, -1, 0, 1, 2)]
    pe = peak_evidence(peaks, shaft_hz=fs, bearing=jis, resolution_hz=0.05, slip=0.0, th=TH)
    ev = DistributedEvidence(peaks=pe, shaft_hz=fs, bearing=jis,
                             motion=Motion(MotionKind.QUASI_PERIODIC))
    h = rule_ball_spall_comb(ev, TH)
    assert h is not None and h.type is FaultType.BALL_DEFECT
    assert rule_ball_spall_comb(dataclasses.replace(ev, envelope_in_run=True), TH) is None
