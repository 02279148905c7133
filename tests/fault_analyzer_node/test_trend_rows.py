"""A trend row from a diagnosis: the ISO channel's velocity, the largest other levels, the
top three hypotheses, the analysis channel's VC levels and the envelope family levels."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fault_analyzer_node.analysis import analyze
from fault_analyzer_node.classify import FaultType, Hypothesis
from fault_analyzer_node.trend_rows import TOP_HYPOTHESES, row_from_diagnosis
from rotorcm.bearings import load_preset
from rotorcm.signals import Quantity, VibrationBlock

FS = 4000.0


def _diagnosis():
    t = np.arange(int(2 * FS)) / FS
    rng = np.random.default_rng(1)
    x = np.vstack([2e-6 * np.sin(2 * math.pi * 40 * t), 5e-6 * np.sin(2 * math.pi * 40 * t)])
    x = x + 1e-9 * rng.standard_normal(x.shape)
    b = VibrationBlock(stamp_ns=0, frame_id="m", quantity=Quantity.DISPLACEMENT, unit="m",
                       sample_rate_hz=FS, first_sample_index=0, channel_names=("x", "y"),
                       samples=x)
    return analyze(b, bearing=load_preset("jis6306"), shaft_hz=40.0)


def test_row_holds_levels_hypotheses_and_family_levels():
    d = _diagnosis()
    hyps = [Hypothesis(FaultType.UNBALANCE, 0.9, 0.3, "1X"),
            Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.5, 0.1, "BPFI"),
            Hypothesis(FaultType.BALL_WAVINESS, 0.4, 0.1, "2BSF"),
            Hypothesis(FaultType.OUTER_RACE_DEFECT, 0.35, 0.2, "BPFO")]
    d = replace(d, faults=hyps, envelope_db={"raw": {"BPFO": 3.5, "BPFI": float("nan")}})
    row = row_from_diagnosis(d, machine="m1", time_ns=123, source="bag")
    iso, overall = d.as_dict()["iso20816"], d.as_dict()["overall"]
    assert (row.machine, row.time_ns, row.source) == ("m1", 123, "bag")
    assert row.iso_channel == "y" and row.velocity_rms_mm_s == iso["velocity_rms_mm_s"]
    assert row.zone == iso["zone"]
    assert row.displacement_pp_um == max(v["displacement_pp_um"] for v in overall.values())
    assert row.displacement_pp_um == pytest.approx(10.0, rel=1e-2)
    assert [h["type"] for h in row.hypotheses] == [
        "unbalance", "inner_race_waviness", "ball_waviness"][:TOP_HYPOTHESES]
    assert (row.top_fault, row.top_confidence, row.top_severity) == ("unbalance",
                                                                     pytest.approx(0.9),
                                                                     pytest.approx(0.3))
    assert row.family_levels == {"raw": {"BPFO": 3.5}}  # NaN left out (JSON)
    assert row.vc_levels == {str(q): a for q, a in d.vc_levels.get(d.channel, {}).items()}
    assert not row.healthy


def test_row_without_levels_or_faults():
    d = replace(_diagnosis(), levels=None, faults=[])
    row = row_from_diagnosis(d, machine="m", time_ns=1)
    assert math.isnan(row.velocity_rms_mm_s) and row.zone == "" and row.top_fault == ""
    assert row.healthy == d.healthy
