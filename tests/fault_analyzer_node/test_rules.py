"""fault_analyzer_node.rules: rules as data, the docs table, the one arbitration."""

from __future__ import annotations

import dataclasses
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
