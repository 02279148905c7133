"""fault_analyzer_node.outputs: one analysed window -> the CDR messages the node publishes."""

from __future__ import annotations

import numpy as np

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.live import WindowResult
from fault_analyzer_node.outputs import window_messages
from fault_analyzer_node.poincare import poincare_section
from rotorcm.bearings import load_preset
from rotorcm.messages import FAULT_REPORT_TYPE, POINCARE_TYPE, SPECTRUM_TYPE
from rotorcm.signals import Quantity, VibrationBlock
from rotorcm.typestore import deserialize

FS, F_S = 2000.0, 25.0
END_NS = 7 * 10**9


def _window(quantity: Quantity = Quantity.DISPLACEMENT) -> WindowResult:
    t = np.arange(int(3 * FS)) / FS
    rng = np.random.default_rng(5)
    scale = 1e-6 if quantity is Quantity.DISPLACEMENT else 1.0  # m or m/s^2
    x = scale * (np.cos(2 * np.pi * F_S * t) + 1e-2 * rng.standard_normal(t.size))
    block = VibrationBlock(4 * 10**9, "disc", quantity, quantity.si_unit, FS, 0,
                           ("disc_x", "disc_y"), np.vstack([x, np.roll(x, 20)]))
    d = analyze(block, bearing=load_preset("jis6306"), shaft_hz=F_S,
                config=AnalyzerConfig(window_s=1.0))
    sec = poincare_section(block.samples, FS, period_s=1.0 / F_S)
    r = WindowResult(diagnosis=d, window=block, section=sec, end_ns=END_NS)
    assert "report" in r.outputs  # analysed with a verdict (not declined as a sensor fault)
    return r


def test_a_displacement_window_gives_spectrum_section_and_report():
    r = _window()
    msgs = window_messages(r, "m1")
    assert [(n, t) for n, t, _ in msgs] == [("spectrum", SPECTRUM_TYPE),
                                            ("poincare", POINCARE_TYPE),
                                            ("report", FAULT_REPORT_TYPE)]
    spec, sec, rep = (deserialize(raw, t) for _, t, raw in msgs)
    amp = r.diagnosis.spectra["amplitude"]
    assert spec.kind == spec.KIND_AMPLITUDE and list(spec.channel_names) == ["disc_x", "disc_y"]
    assert spec.df == amp.resolution and spec.amplitude_unit == "m"
    assert spec.amplitudes.size == 2 * spec.bins_per_channel
    assert sec.point_count == r.section.points.shape[0] and sec.unit == "m"
    assert rep.machine_id == "m1" and rep.bearing == "jis6306" and rep.shaft_hz == F_S
    for m in (spec, sec, rep):
        assert (m.header.stamp.sec, m.header.stamp.nanosec) == (7, 0)
        assert m.header.frame_id == "disc"
    motion = r.diagnosis.motion.label
    assert rep.motion_type == ("" if motion == "unknown" else motion) == sec.motion_type


def test_an_acceleration_window_adds_the_envelope_spectrum():
    r = _window(Quantity.ACCELERATION)
    names = [n for n, _, _ in window_messages(r, "m1")]
    assert names == ["spectrum", "envelope", "poincare", "report"]
    env = deserialize(window_messages(r, "m1")[1][2], SPECTRUM_TYPE)
    assert env.kind == env.KIND_ENVELOPE and env.amplitude_unit == "(m/s^2)^2"
    assert list(env.channel_names) == [r.diagnosis.channel]


def test_given_fault_dicts_carry_the_fitted_size_into_the_report():
    """The node passes the window's faults with the live fit's size fields (issue 16)."""
    r = _window()
    faults = [{"type": "unbalance", "confidence": 0.9, "severity": 0.4, "evidence": "1X",
               "size": {"parameter": "eccentricity_m", "value": 3e-5, "low": 2e-5,
                        "high": 4e-5, "unit": "m"}, "misfit": 0.6,
               "size_note": "fit of this window (1.0 s)"}]
    rep = deserialize(window_messages(r, "m1", faults)[-1][2], FAULT_REPORT_TYPE)
    (h,) = rep.hypotheses
    assert (h.fault_type, h.size_parameter, h.size_unit, h.size_value, h.size_low,
            h.size_high, h.misfit, h.size_note) == (
        "unbalance", "eccentricity_m", "m", 3e-5, 2e-5, 4e-5, 0.6, "fit of this window (1.0 s)")
    plain = deserialize(window_messages(r, "m1")[-1][2], FAULT_REPORT_TYPE)
    assert all(p.size_parameter == "" and np.isnan(p.size_value) for p in plain.hypotheses)
