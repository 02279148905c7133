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
from rotorcm.signals import Quantity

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


def test_beside_1x_an_order_with_its_sidebands_stands_out_of_a_smooth_torus():
    """h7: beside a 1X line the unbalance torus |q·f_vc − m·f_s| decays smoothly in m from
    its own lines m ≤ 3, so no order stands out of its neighbours N ± 4 (the lower one is
    always the stronger);
    an inner-race order N = 20 modulated by the rotating load (sidebands at orders 19 and
    21, the first orders N ± 1, 0.8 of the carrier) stands out of orders 16 and 24 and is
    reported with its order, though the torus orders 4–9 hold more energy and its own
    sidebands fail the old stand-out over N ± 1."""
    fs = 16.667
    jis, fr, lines = _lines_at(fs)
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.1, "slip": 0.0,
          "motion": Motion(MotionKind.QUASI_PERIODIC), "th": TH}
    torus = [LabelledPeak(fs, 1.0, 1e4, "1X", lines["1X"]),
             LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])]
    torus += [LabelledPeak(abs(q * fr.vc_hz - m * fs), 0.3 * 0.6 ** (m - 1), 300.0, "")
              for m in range(1, 10) for q in (1, 2, 3)]
    race = [LabelledPeak(abs(q * fr.vc_hz - m * fs), a, 300.0, "")
            for q in (2, 3) for m, a in ((20, 0.03), (19, 0.024), (21, 0.024))]

    def inner(pk):
        return [h for h in classify_distributed(pk, **kw)
                if h.type is FaultType.INNER_RACE_WAVINESS and h.confidence >= TH.report_confidence]

    assert not inner(torus), inner(torus)[0].evidence
    found = inner(torus + race)
    assert found and found[0].wave_order == 20, [h.evidence for h in found]
    assert "orders N ± 4" in found[0].evidence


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


def test_clearance_is_measured_by_the_journals_sink_along_the_load():
    """h5: the journals sink along the load by the extra gap. Sunk by 1.1 γ0 against the
    healthy baseline: excessive clearance (gap ≈ 2.1 γ0) even with no 1X line; at the
    baseline's position the bearing is measured tight, so a dominant 1X with a subharmonic
    (the spectral signature) is no clearance; a rotating load above the static load lifts
    the journal off the bottom of its clearance, and the spectral rule judges again."""
    from fault_analyzer_node.evidence import PeakEvidence
    from fault_analyzer_node.position import StaticShift
    from fault_analyzer_node.rules import DistributedEvidence, rule_excessive_clearance

    jis, fr, lines = _lines_at(25.0)
    one_x = LabelledPeak(25.0, 3.0, 1e3, "1X", lines["1X"])
    half = LabelledPeak(12.5, 1.0, 1e3, "X/2", lines["X/2"])
    pe = PeakEvidence(strong=(one_x, half), total=10.0, a1x=3.0, snr_1x=1e3, a_vc=0.0,
                      f_vc=fr.vc_hz, subharmonics=(half,), torus=(one_x,))
    ev = DistributedEvidence(peaks=pe, shaft_hz=25.0, bearing=jis,
                             motion=Motion(MotionKind.PERIODIC, 2))
    spectral = rule_excessive_clearance(ev, TH)
    assert spectral is not None and spectral.confidence > 0.5
    tight = StaticShift(26.2e-6, 26.0e-6, 20e-6, "healthy baseline", ("journal_l_y",))
    assert rule_excessive_clearance(dataclasses.replace(ev, static=tight), TH) is None
    loose = StaticShift(48e-6, 26e-6, 20e-6, "healthy baseline", ("journal_l_y",))
    no_1x = dataclasses.replace(ev, peaks=PeakEvidence(strong=(half,), total=1.0,
                                                       subharmonics=(half,)), static=loose)
    h = rule_excessive_clearance(no_1x, TH)
    assert h is not None and h.confidence > 0.8 and "2.10 ×" in h.evidence
    lifted = dataclasses.replace(ev, static=tight, unbalance_load_ratio=1.5)
    assert rule_excessive_clearance(lifted, TH) == spectral


def test_a_lifted_journal_is_no_gauge_of_its_clearance():
    """h5: an excursion of 3 γ0 is excessive clearance while the journal rests in its
    clearance; when the measured unbalance's rotating force exceeds the static load the
    journal orbits under a dynamic load the rotor's resonances amplify, so its excursion is no
    gauge: without a nonlinear sign nothing is left of the clearance hypothesis."""
    from fault_analyzer_node.evidence import JournalEvidence, PeakEvidence
    from fault_analyzer_node.rules import DistributedEvidence, rule_excessive_clearance

    jis, fr, lines = _lines_at(60.0)
    one_x = LabelledPeak(60.0, 3.0, 1e3, "1X", lines["1X"])
    pe = PeakEvidence(strong=(one_x,), total=9.0, a1x=3.0, snr_1x=1e3, f_vc=fr.vc_hz,
                      torus=(one_x,))
    ev = DistributedEvidence(peaks=pe, shaft_hz=60.0, bearing=jis,
                             motion=Motion(MotionKind.QUASI_PERIODIC),
                             journal=JournalEvidence(60e-6, 20e-6), unbalance_load_ratio=0.5)
    resting = rule_excessive_clearance(ev, TH)
    assert resting is not None and resting.confidence > 0.8
    assert rule_excessive_clearance(dataclasses.replace(ev, unbalance_load_ratio=2.0),
                                    TH) is None


def test_outer_race_defect_yields_to_a_measured_clearance_only():
    """h5: a loose bearing's balls strike the outer race entering the load zone at BPFO: an
    outer-race impact comb yields to a measured clearance (1 − c), not to a clearance
    inferred from the spectrum, and no other defect yields."""
    ec, od, bd = (FaultType.EXCESSIVE_CLEARANCE, FaultType.OUTER_RACE_DEFECT,
                  FaultType.BALL_DEFECT)
    group = [[_h(ec, 0.9, measured=True), _h(od, 0.8), _h(bd, 0.7)]]
    by = {h.type: h.confidence for h in arbitrate(group, TH)}
    assert od not in by and by[bd] == pytest.approx(0.7)
    kept = {h.type: h.confidence for h in arbitrate(group, TH, keep_all=True)}
    assert kept[od] == pytest.approx(0.8 * (1 - 0.9))
    inferred = {h.type: h.confidence for h in arbitrate([[_h(ec, 0.9), _h(od, 0.8)]], TH)}
    assert inferred[od] == pytest.approx(0.8)


# ------------------------------------------------------------------ h6: inner-race and ball
# waviness line sets (issue 15)


def _wavy(fs: float, res: float, spec, one_x: float = 0.0):
    """classify_distributed of a VC line (+ 1X of amplitude ``one_x``) and ``spec`` =
    [(shaft order, amplitude, label)] on the JIS 6306; labelled lines carry their
    kinematic Line, as the analyzer's labeller gives them."""
    jis, fr, lines = _lines_at(fs)
    lines.update({ln.label: ln for ln in kinematic_lines(fs, jis, fmax_hz=60 * fs,
                                                         n_harmonics=4)})
    pk = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])]
    if one_x:
        pk.append(LabelledPeak(fs, one_x, 1e4, "1X", lines["1X"]))
    pk += [LabelledPeak(o * fs, a, 300.0, lab, lines[lab] if lab else None)
           for o, a, lab in spec]
    return classify_distributed(pk, shaft_hz=fs, bearing=jis, resolution_hz=res, slip=0.02,
                                motion=Motion(MotionKind.QUASI_PERIODIC), th=TH)


def _of(hyps, t: FaultType):
    return [h for h in hyps if h.type is t and h.confidence >= TH.report_confidence]


def test_inner_race_order_above_four_per_ball_is_found_at_its_own_vc_harmonics():
    """Order N = 38 on 8 balls: its lines |q·f_vc − 38·f_s| are strongest at q ≈ N/Nb = 5
    (docs/model.md §4.2); the analyzer searched q ≤ 4 and N ≤ 34. The q = 6 line lies 0.016
    f_s from 6VC+1X, inside the slip band the labeller matches with, but 6 bins from it: with
    the VC line measured it is no torus line."""
    fs, fr = 20.0, load_preset("jis6306").frequencies(20.0)
    f5, f6 = (38 * fs - q * fr.vc_hz for q in (5, 6))
    assert abs(f6 - (6 * fr.vc_hz + fs)) > 5 * 0.05  # the premise: 6 bins from 6VC+1X
    w = _of(_wavy(fs, 0.05, [(f5 / fs, 0.5, ""), (f6 / fs, 0.3, "6VC+1X")]),
            FaultType.INNER_RACE_WAVINESS)
    assert w and w[0].wave_order == 38


def test_inner_race_line_with_its_second_harmonic_is_one_order():
    """The Hertz contact squares the waviness term: the Yhland line of order 9, 9X − VC, and
    its second harmonic 18X − 2VC identify order 9 (alone each is one line of an order)."""
    w = _of(_wavy(20.0, 0.05, [(5.9154, 1.0, "BPFI+1X"), (11.8308, 0.3, "")]),
            FaultType.INNER_RACE_WAVINESS)
    assert w and w[0].wave_order == 9
    assert not _of(_wavy(20.0, 0.05, [(5.9154, 1.0, "BPFI+1X")]),
                   FaultType.INNER_RACE_WAVINESS)


def test_inner_race_line_with_unbalance_sidebands_is_a_comb():
    """Beside a 1X line the rotating load modulates each line at f_s: 4·BPFI of order
    32 = 4·Nb with its sidebands ±1X is an inner-race comb (simulated order 36 on 9 balls at
    5771 rpm: 4·BPFI ± 1X were its only lines above the noise); lines filling the orders
    alike beyond the sideband reach (N ± 4, h7: a torus, not one order and its modulation)
    are not."""
    bpfi4 = 32 - 4 * 3.0846154
    w = _of(_wavy(20.0, 0.05, [(bpfi4, 1.0, ""), (bpfi4 - 1, 0.3, ""), (bpfi4 + 1, 0.3, "")],
                  one_x=5.0), FaultType.INNER_RACE_WAVINESS)
    assert w and w[0].wave_order == 32 and "sidebands" in w[0].evidence
    flat = _wavy(20.0, 0.05, [(bpfi4 + k, 1.0, "") for k in range(-4, 5)], one_x=5.0)
    assert not _of(flat, FaultType.INNER_RACE_WAVINESS)


def test_lines_on_an_inner_race_order_are_no_ball_comb():
    """Order 16 on 8 balls puts 2·BPFI and 16X − 3VC within half a bin of 4·BSF ± 4·FTF
    (simulated at 1377 rpm: called ball waviness 0.98); exactly on the inner-race lines they
    are its evidence, and a weak 4·BSF − FTF does not make them a ball comb."""
    fs = 22.951
    jis = load_preset("jis6306")
    fr = jis.frequencies(fs)
    inner = [16 * fs - q * fr.vc_hz for q in (2, 3)]
    ball = [4 * fr.bsf_hz + k * fr.ftf_hz for k in (4, -4)]
    assert all(abs(a - b) < 0.5 * 0.4 for a, b in zip(inner, ball, strict=True))  # premise
    h = _wavy(fs, 0.4, [(inner[0] / fs, 1.0, ""), (inner[1] / fs, 0.1, ""),
                        ((4 * fr.bsf_hz - fr.ftf_hz) / fs, 0.01, "")])
    top = max(h, key=lambda x: x.confidence)
    assert top.type is FaultType.INNER_RACE_WAVINESS and top.wave_order == 16
    assert not _of(h, FaultType.BALL_WAVINESS)


def test_cage_harmonics_of_one_ball_are_ball_waviness():
    """Identical balls repeat with f_vc = Nb·FTF; three cage harmonics k·FTF (k not a
    multiple of Nb) are one ball unlike the others (simulated wavy balls: 2·FTF, 3·FTF
    30–48 dB over the healthy twin while N·BSF ± FTF lay under the noise); two are not."""
    f_c = 0.38557692
    three = _of(_wavy(25.0, 0.1, [(k * f_c, 0.2, "") for k in (1, 2, 3)]),
                FaultType.BALL_WAVINESS)
    assert three and "cage harmonics" in three[0].evidence and three[0].wave_order is None
    assert not _of(_wavy(25.0, 0.1, [(k * f_c, 0.2, "") for k in (1, 2)]),
                   FaultType.BALL_WAVINESS)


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
    """Where an envelope analysis runs (velocity or accelerometer), the displacement record's
    comb rule stays silent (an inner spall's dense lines can fill a ball comb there; the
    receptance rolls the high orders off); h5: the velocity record counts the comb's
    breadth (simulated dv spalls: the comb over 2…12·BSF in velocity, the envelope's SK 0.06,
    called ball waviness 1.00)."""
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
    assert rule_ball_spall_comb(dataclasses.replace(ev, envelope_in_run=True,
                                                    quantity=Quantity.DISPLACEMENT), TH) is None
    for q in (Quantity.VELOCITY, Quantity.ACCELERATION):
        hv = rule_ball_spall_comb(dataclasses.replace(ev, envelope_in_run=True, quantity=q), TH)
        assert hv is not None and hv.confidence == pytest.approx(h.confidence)


# ------------------------------------------------------------------ h3: ball spall vs ball waviness


def _ball_evidence(orders_amps, *, fs: float = 25.0, ks=(-2, -1, 0, 1, 2),
                   envelope_in_run: bool = False):
    """DistributedEvidence of a VC line and cage-modulated ball combs ``o·BSF + k·FTF`` of
    the given (order, amplitude) on the JIS 6306 (an order with ``ks=(0,)`` is one line)."""
    from fault_analyzer_node.rules import DistributedEvidence, peak_evidence

    jis, fr, lines = _lines_at(fs)
    peaks = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])]
    for o, a, kk in orders_amps:
        peaks += [LabelledPeak(o * fr.bsf_hz + k * fr.ftf_hz, a, 300.0, "") for k in kk]
    pe = peak_evidence(peaks, shaft_hz=fs, bearing=jis, resolution_hz=0.05, slip=0.0, th=TH)
    return DistributedEvidence(peaks=pe, shaft_hz=fs, bearing=jis,
                               motion=Motion(MotionKind.QUASI_PERIODIC),
                               envelope_in_run=envelope_in_run)


def test_ball_combs_at_orders_no_single_wave_order_makes_are_a_spall():
    """h3: one wavy ball of order N has its lines at multiples of N·BSF only; combs at 4 and
    6·BSF (gcd 2) with a weak 2·BSF line are no order-6 waviness but a spall's pulse train
    raised near a rotor resonance (simulated JIS 6306 at 691 rpm, w = 0.09 rad: 2·BSF
    −25 dB, 4·BSF −14 dB, 6·BSF −9 dB of the line energy, called ball waviness N = 6 1.00)."""
    from fault_analyzer_node.rules import rule_ball_spall_comb, rule_ball_waviness

    ev = _ball_evidence([(2, 0.03, (0,)), (4, 0.08, (-2, -1, 0, 1, 2)),
                         (6, 0.1, (-2, -1, 0, 1, 2))])
    wavy = rule_ball_waviness(ev, TH)
    assert wavy is not None and wavy.wave_order == 2 and "share no divisor" in wavy.evidence
    spall = rule_ball_spall_comb(ev, TH)
    assert spall is not None and spall.confidence > 0.5
    top = arbitrate([[wavy, spall]], TH)[0]
    assert top.type is FaultType.BALL_DEFECT
    # without the 2·BSF line the pattern is no spall's (its fundamental is 2·BSF)
    assert rule_ball_spall_comb(_ball_evidence([(4, 0.08, (-2, -1, 0, 1, 2)),
                                                (6, 0.1, (-2, -1, 0, 1, 2))]), TH) is None


def test_a_ball_comb_confined_to_multiples_of_n_rules_out_a_spall():
    """h3: a comb at 8·BSF alone (and 16·BSF), 2·BSF empty, is a wavy ball of order 8: a
    spall's impacts in the envelope (a wavy ball that loses contact strikes too) yield to it
    (simulated 6305 / SKF 6205, N = 8 and 10 with velocity or accelerometer: called ball
    defect 0.56–0.73 with the ball waviness yielding). One line at 2·BSF lifts the exclusion:
    then the envelope's spall ranks first as before."""
    from fault_analyzer_node.rules import rule_ball_waviness

    comb8 = [(8, 0.1, (-2, -1, 0, 1, 2)), (16, 0.03, (-1, 0, 1))]
    wavy = rule_ball_waviness(_ball_evidence(comb8, envelope_in_run=True), TH)
    assert wavy is not None and wavy.wave_order == 8
    assert wavy.excludes == (FaultType.BALL_DEFECT,) and "2·BSF is empty" in wavy.evidence
    spall = Hypothesis(FaultType.BALL_DEFECT, 0.7, 0.5, "envelope", impacts=0.9)
    by = {h.type: h.confidence for h in arbitrate([[wavy, spall]], TH, keep_all=True)}
    assert by[FaultType.BALL_WAVINESS] == pytest.approx(wavy.confidence)
    assert by[FaultType.BALL_DEFECT] == pytest.approx(0.7 * (1 - wavy.confidence))
    # a race spall's own confidence still ranks before the wavy ball
    inner = Hypothesis(FaultType.INNER_RACE_DEFECT, 0.9, 0.5, "envelope", impacts=0.9)
    by = {h.type: h.confidence for h in arbitrate([[wavy, inner]], TH, keep_all=True)}
    assert by[FaultType.BALL_WAVINESS] == pytest.approx(wavy.confidence * 0.1)
    # the occupied orders' common divisor is the wave order: 4 and a stronger 8·BSF (the
    # rotor's response raising the contact's harmonic) are N = 4 (simulated 6305, N = 4,
    # velocity record: 8·BSF 12 dB over 4·BSF, was read N = 8 and not confined)
    n4 = rule_ball_waviness(_ball_evidence([(4, 0.03, (-1, 0, 1)), (8, 0.1, (-2, -1, 0, 1, 2))]),
                            TH)
    assert n4 is not None and n4.wave_order == 4 and n4.excludes == (FaultType.BALL_DEFECT,)
    # another record of the run that does not confine the comb keeps the old arbitration
    loose = rule_ball_waviness(_ball_evidence([*comb8, (2, 0.02, (0,))]), TH)
    assert loose is not None and loose.excludes == ()
    top = arbitrate([[wavy, spall], [loose]], TH)[0]
    assert top.type is FaultType.BALL_DEFECT


def test_ball_comb_confinement_counts_every_occupied_order():
    """h3: the comb's occupied orders, not only the cage-modulated ones, decide: a single
    line at 4·BSF beside an 8·BSF comb is not a multiple-of-8 pattern; orders below 4 never
    confine (N = 2 shares the spall's comb)."""
    from fault_analyzer_node.rules import _BallCombs

    comb8 = [(8, 0.1, (-2, -1, 0, 1, 2))]
    assert _BallCombs.of(_ball_evidence(comb8), TH).confined(8)
    mixed = _BallCombs.of(_ball_evidence([*comb8, (4, 0.05, (0,))]), TH)
    assert mixed.orders == (8,) and mixed.touched == (4, 8) and not mixed.confined(8)
    two = _BallCombs.of(_ball_evidence([(2, 0.1, (-2, -1, 0, 1, 2))]), TH)
    assert not two.confined(2) and not two.broad


def test_a_ball_comb_reaching_three_orders_is_a_spall_when_it_falls_as_a_pulse_train():
    """h3: displacement falls as 1/f² above the rotor's modes, so a spall's flat comb reads
    2·BSF 10–27 dB over 4·BSF there (simulated displacement-only spalls, 6305 / 6205 at
    1240–4204 rpm: occupied orders 2, 4, 6 (8, 12), all called ball waviness 1.00); an
    N = 2 waviness' products die out by 6·BSF. Occupying spall_comb_min_orders = 3 even
    orders, 2·BSF cage-modulated among them, is a spall; two orders so falling are not.
    A comb falling faster than a step's 1/h through the mass line (1/h³ in displacement:
    6 + 18 dB at 4·BSF, 6 + 29 dB at 6·BSF) is a waviness' products, whatever its breadth
    (the 1 µm N = 2 example bag: 2·BSF 44 dB over 4·BSF, was called ball defect 0.72)."""
    from fault_analyzer_node.rules import rule_ball_spall_comb, rule_ball_waviness

    full = (-2, -1, 0, 1, 2)
    ev = _ball_evidence([(2, 0.1, full), (4, 0.01, (-1, 0)), (6, 0.008, (0, 1))])
    spall = rule_ball_spall_comb(ev, TH)
    assert spall is not None and "2, 4, 6·BSF" in spall.evidence
    wavy = rule_ball_waviness(ev, TH)
    assert wavy is not None
    assert arbitrate([[wavy, spall]], TH)[0].type is FaultType.BALL_DEFECT
    assert rule_ball_spall_comb(_ball_evidence([(2, 0.1, full), (4, 0.01, (-1, 0))]),
                                TH) is None
    assert rule_ball_spall_comb(dataclasses.replace(ev, envelope_in_run=True), TH) is None
    steep = _ball_evidence([(2, 0.1, full), (4, 0.0006, (-1, 0)), (6, 0.0003, (0, 1))])
    assert rule_ball_spall_comb(steep, TH) is None  # 44 and 50 dB: beyond 24 and 35 dB
    assert rule_ball_waviness(steep, TH) is not None
    # velocity sees one power of f less of the mass line: 2·BSF 24 dB over 4·BSF is too
    # steep there (6 + 12 dB), and as steep in displacement a pulse train's
    vel = dataclasses.replace(ev, envelope_in_run=True, quantity=Quantity.VELOCITY)
    assert rule_ball_spall_comb(vel, TH) is None
    with pytest.raises(ParameterError, match="spall_comb_min_orders"):
        ClassifierThresholds(spall_comb_min_orders=1)


# ------------------------------------------------------------------ h4: inner-race spall
# lattice from the line spectrum (issue 15)


def _spall_evidence(fs: float, orders_q, one_x: float = 0.0):
    """DistributedEvidence of a VC line (+ 1X) and unlabelled lines of the inner-race wave
    orders N at their members q, ``|q·f_vc − N·f_s|`` (amplitude 0.1), on the JIS 6306."""
    from fault_analyzer_node.rules import DistributedEvidence, peak_evidence

    jis, fr, lines = _lines_at(fs)
    pk = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])]
    if one_x:
        pk.append(LabelledPeak(fs, one_x, 1e4, "1X", lines["1X"]))
    pk += [LabelledPeak(abs(q * fr.vc_hz - n * fs), 0.1, 300.0, "") for n, q in orders_q]
    pe = peak_evidence(pk, shaft_hz=fs, bearing=jis, resolution_hz=0.05, slip=0.0, th=TH)
    return DistributedEvidence(peaks=pe, shaft_hz=fs, bearing=jis,
                               motion=Motion(MotionKind.QUASI_PERIODIC))


def test_inner_spall_fills_adjacent_sidebands_of_three_bpfi_harmonics():
    """h4: a spall holds every wave order, so h·BPFI + l·f_s (order N = h·Nb + l, member
    q = h) shows adjacent sidebands at consecutive harmonics (simulated displacement-only
    inner spalls of 2–27 µm were called healthy or waviness); two harmonics are not enough,
    one waviness order with its Hertz harmonic 2N fills no more."""
    from fault_analyzer_node.rules import rule_inner_spall_comb

    nb = 8
    lattice = [(h * nb + sb, h) for h in (1, 2, 3) for sb in (-1, 0, 1)]
    spall = rule_inner_spall_comb(_spall_evidence(20.0, lattice), TH)
    assert spall is not None and spall.type is FaultType.INNER_RACE_DEFECT
    assert spall.confidence > 0.7 and "3 harmonics" in spall.evidence
    two = [(n, q) for n, q in lattice if q < 3]
    assert rule_inner_spall_comb(_spall_evidence(20.0, two), TH) is None
    # a waviness N = 9 and its harmonic 18 at every member q: one line per harmonic and order
    wavy = [(n, q) for n in (9, 18) for q in range(1, 6)]
    assert rule_inner_spall_comb(_spall_evidence(20.0, wavy), TH) is None


def test_multiples_of_one_order_are_no_spall_lattice():
    """A strong low-order waviness (simulated N = 5 of 2.6 µm on 8 balls) brings its Hertz
    harmonics 5, 10, 15, 20, 25, which put two lines at each of three BPFI harmonics, but
    never adjacent orders: no spall. With an unbalance modulating its lines (±1X), adjacent
    sidebands appear only at the harmonics of N and 2N."""
    from fault_analyzer_node.rules import rule_inner_spall_comb

    harmonics = [(n, round(n / 8)) for n in (5, 10, 15, 20, 25)]
    assert rule_inner_spall_comb(_spall_evidence(20.0, harmonics), TH) is None
    modulated = [(n + m, h) for n, h in ((18, 2), (36, 4), (36, 5)) for m in (-1, 0, 1)]
    assert rule_inner_spall_comb(_spall_evidence(20.0, modulated, one_x=5.0), TH) is None
    with pytest.raises(ParameterError, match="inner_spall_min_harmonics"):
        ClassifierThresholds(inner_spall_min_harmonics=0)


def test_inner_race_waviness_yields_to_the_spall_lattice():
    """The lattice's lines are also lines of single orders: the waviness rule finds an order
    among them, and yields to the spall in the arbitration (simulated #54: 26.6 µm inner
    spall, displacement only, was inner-race waviness 0.40)."""
    nb, fs = 8, 20.0
    jis, fr, lines = _lines_at(fs)
    pk = [LabelledPeak(fr.vc_hz, 2.0, 1e4, "VC", lines["VC"])] + [
        LabelledPeak(h * nb * fs - h * fr.vc_hz + sb * fs, 0.1, 300.0, "")
        for h in (1, 2, 3) for sb in (-1, 0, 1)]
    out = classify_distributed(pk, shaft_hz=fs, bearing=jis, resolution_hz=0.05, slip=0.0,
                               motion=Motion(MotionKind.QUASI_PERIODIC), th=TH)
    assert out[0].type is FaultType.INNER_RACE_DEFECT
    wavy = [h for h in out if h.type is FaultType.INNER_RACE_WAVINESS]
    assert not wavy or wavy[0].confidence < 0.2


def test_clearance_without_reference_from_the_journals_vc_modulation():
    """h5: without journal position or baseline and without a dominant 1X, a journal VC line
    well over the largest a gap below the alarm makes is excessive clearance; within the
    model tolerance it is not, nor when the journal lifts off under the unbalance."""
    from fault_analyzer_node.clearance import VcModulation
    from fault_analyzer_node.evidence import PeakEvidence
    from fault_analyzer_node.rules import DistributedEvidence, rule_excessive_clearance

    jis, fr, lines = _lines_at(20.0)
    vc = LabelledPeak(fr.vc_hz, 1.0, 1e3, "VC", lines["VC"])
    pe = PeakEvidence(strong=(vc,), total=1.0, a_vc=1.0, f_vc=fr.vc_hz, vc=(vc,),
                      vc_measured=True)
    ev = DistributedEvidence(peaks=pe, shaft_hz=20.0, bearing=jis,
                             motion=Motion(MotionKind.PERIODIC, 1))
    assert rule_excessive_clearance(ev, TH) is None
    loose = VcModulation((0.8e-6, 0.05e-6), (0.24e-6, 0.06e-6), "journal_l_y", fr.vc_hz,
                         198.6, 15e-6)
    h = rule_excessive_clearance(dataclasses.replace(ev, vc_modulation=loose), TH)
    assert h is not None and h.confidence == pytest.approx(TH.vc_model_max_score)
    assert not h.measured and TH.vc_model_max_score < 0.7  # never a confident call alone
    assert "+10.5 dB" in h.evidence
    nominal = dataclasses.replace(loose, measured_m=(0.3e-6, 0.05e-6))
    assert rule_excessive_clearance(dataclasses.replace(ev, vc_modulation=nominal), TH) is None
    lifted = dataclasses.replace(ev, vc_modulation=loose, unbalance_load_ratio=1.5)
    assert rule_excessive_clearance(lifted, TH) is None


def test_outer_spall_without_reference_needs_proven_impacts_and_outranks_outer_waviness():
    """h5: BPFO = f_vc, so without a healthy reference the outer-race family of a velocity
    record is not scored; proven impacts (SK beyond the 2·Nb − 2 of any smooth ball passage)
    are a spall's, and score it after all, scaled by their certainty. Outer-race waviness,
    judged by the same VC lines, yields to that certainty."""
    from fault_analyzer_node.classify import DefectScore, impact_certainty
    from fault_analyzer_node.impulsive import Impulsiveness
    from fault_analyzer_node.rules import outer_spall_from_impacts
    from rotorcm.signals import Quantity

    od, ir, bd, ow = (FaultType.OUTER_RACE_DEFECT, FaultType.INNER_RACE_DEFECT,
                      FaultType.BALL_DEFECT, FaultType.OUTER_RACE_WAVINESS)
    scores = [DefectScore(v, {od: 20.0, ir: 3.0, bd: 2.0}) for v in ("raw", "cpw", "kurtogram")]
    imp = Impulsiveness(Quantity.VELOCITY, 30.0, 20.0, 10.0, (1000.0, 2000.0), -10.0)
    h = outer_spall_from_impacts(scores, imp, n_balls=8, th=TH)
    p = impact_certainty(30.0, 8, TH)
    assert h is not None and h.type is od and h.impacts == pytest.approx(p)
    assert 0.6 < h.confidence <= p + 1e-12 and "impacts certain to" in h.evidence
    smooth = dataclasses.replace(imp, spectral_kurtosis=10.0)  # below the bound 14
    assert outer_spall_from_impacts(scores, smooth, n_balls=8, th=TH) is None
    unresolved = dataclasses.replace(imp, band_level_db=-80.0)
    assert outer_spall_from_impacts(scores, unresolved, n_balls=8, th=TH) is None
    assert outer_spall_from_impacts(scores, None, n_balls=8, th=TH) is None
    out = arbitrate([[Hypothesis(ow, 1.0, 0.5, "vc lines"), h]], TH)
    assert [x.type for x in out] == [od, ow]
    assert out[1].confidence == pytest.approx(1.0 - p)


def test_measured_unbalance_keeps_its_margin_beside_a_bearing_fault_s_lines():
    """h3: the forward 1X force on the disc is the unbalance's alone, so a measured
    eccentricity over the alarm is its own contrast: a bearing fault whose lines hold the
    line energy (a VC line 30 × the 1X) does not push a measured 13 µm below the report
    level (before: 0.03, unreported). At the alarm the score falls continuously to 0, and
    below it there is no unbalance."""
    from fault_analyzer_node.evidence import PeakEvidence
    from fault_analyzer_node.rules import DistributedEvidence, rule_unbalance

    jis, fr, lines = _lines_at(12.0)
    one_x = LabelledPeak(12.0, 1.0, 1e3, "1X", lines["1X"])
    vc = LabelledPeak(fr.vc_hz, 30.0, 1e4, "VC", lines["VC"])
    pe = PeakEvidence(strong=(one_x, vc), total=1.0 + 900.0, a1x=1.0, snr_1x=1e3, a_vc=30.0,
                      torus=(one_x,))
    ev = DistributedEvidence(peaks=pe, shaft_hz=12.0, bearing=jis,
                             motion=Motion(MotionKind.PERIODIC, 1), eccentricity_m=13e-6,
                             unbalance_load_ratio=0.01)
    h = rule_unbalance(ev, TH)
    assert h is not None and h.measured and h.confidence > 0.5, h
    at_alarm = rule_unbalance(dataclasses.replace(ev, eccentricity_m=10.0e-6), TH)
    assert at_alarm is not None and at_alarm.confidence < 0.05
    assert rule_unbalance(dataclasses.replace(ev, eccentricity_m=9.9e-6), TH) is None
    # from the lines alone (no force balance) the share of the line energy still rules
    inferred = rule_unbalance(dataclasses.replace(ev, eccentricity_m=None), TH)
    assert inferred is not None and inferred.confidence < TH.report_confidence


# ------------------------------------------------------------------ h6 (second pass): a
# measured loose bearing's combination lines


def test_inner_race_waviness_yields_to_a_measured_clearance_only():
    """A measured loose bearing's nonlinear contact makes dense combination lines that the
    inner-race families catch by coincidence: the waviness yields 1 − c to a measured
    excessive clearance, not to one inferred from the spectrum (which an inner race's own
    lines beside a 1X line can raise)."""
    iw, ec = FaultType.INNER_RACE_WAVINESS, FaultType.EXCESSIVE_CLEARANCE
    kept = {h.type: h.confidence
            for h in arbitrate([[_h(iw, 1.0), _h(ec, 0.9, measured=True)]], TH, keep_all=True)}
    assert kept[iw] == pytest.approx(0.1) and kept[ec] == pytest.approx(0.9)
    inferred = {h.type: h.confidence for h in arbitrate([[_h(iw, 1.0), _h(ec, 0.9)]], TH)}
    assert inferred[iw] == pytest.approx(1.0)


def test_a_loose_bearing_s_comb_about_vc_2_is_no_inner_race_order():
    """Pairs of lines ±x about the sub-harmonics VC/2 and 3VC/2 (a loose contact's period
    doubling, modulated) sum to multiples of f_vc, as any two lines of one inner-race order
    on opposite branches do, so they fit some order N by coincidence (here N = 30 at
    q = 9…12, far from its load-zone line q ≈ N/Nb): with the journals measuring 3 × the
    nominal gap the waviness yields to the clearance; without them it stands (the lines
    alone cannot tell)."""
    fs = 25.0
    jis, fr, lines = _lines_at(fs)
    f_vc = fr.vc_hz
    comb = sorted(abs(q * f_vc - 30 * fs) for q in (9, 10, 11, 12))
    # the premise: pairs symmetric about VC/2 and about 3VC/2
    assert comb[0] + comb[1] == pytest.approx(f_vc)
    assert comb[1] + comb[3] == pytest.approx(3 * f_vc)
    pk = [LabelledPeak(f_vc, 2.0, 1e4, "VC", lines["VC"]),
          LabelledPeak(f_vc / 2, 1.0, 1e4, "VC/2", lines["VC/2"])]
    pk += [LabelledPeak(f, 0.3, 300.0, "") for f in comb]
    kw = {"shaft_hz": fs, "bearing": jis, "resolution_hz": 0.1, "slip": 0.0,
          "motion": Motion(MotionKind.PERIODIC, 2), "th": TH}

    def reported(**extra):
        return {h.type: h for h in arbitrate([classify_distributed(pk, **kw, **extra)], TH)}

    alone = reported()
    assert FaultType.INNER_RACE_WAVINESS in alone
    assert alone[FaultType.INNER_RACE_WAVINESS].wave_order == 30
    loose = reported(journal_excursion_m=3.0 * jis.radial_gap_m)
    assert loose[FaultType.EXCESSIVE_CLEARANCE].measured
    assert FaultType.INNER_RACE_WAVINESS not in loose
