"""VC harmonics per channel against a healthy baseline (outer-race waviness, docs/model.md §4.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze, merge_hypotheses
from fault_analyzer_node.classify import ClassifierThresholds, FaultType, Hypothesis
from fault_analyzer_node.spectra import amplitude_spectrum
from fault_analyzer_node.vc_baseline import (
    VcBaseline,
    outer_waviness_hypothesis,
    vc_harmonic_levels,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

JIS = load_preset("jis6306")
FS, F_S, DUR = 4000.0, 25.0, 8.0
TH = ClassifierThresholds()


def _record(vc_amps_x, vc_amps_y, *, f_s=F_S, noise=1e-9, seed=0):
    """Two probes with VC harmonics of the given amplitudes (q = 1, 2, …), seeded noise."""
    t = np.arange(int(DUR * FS)) / FS
    fvc = JIS.frequencies(f_s).vc_hz
    rng = np.random.default_rng(seed)
    rows = []
    for amps, phase in ((vc_amps_x, 0.0), (vc_amps_y, 1.1)):
        v = sum(a * np.cos(2 * np.pi * q * fvc * t + q * phase) for q, a in enumerate(amps, 1))
        rows.append(v + noise * rng.standard_normal(t.size))
    return VibrationBlock(stamp_ns=0, frame_id="rotor", quantity=Quantity.DISPLACEMENT,
                          unit="m", sample_rate_hz=FS, first_sample_index=0,
                          channel_names=("disc_x", "disc_y"), samples=np.vstack(rows))


def _shaft(f_s=F_S):
    kp = (np.arange(0, DUR * f_s) / f_s * 1e9).astype(np.int64)
    return ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=kp,
                          first_revolution_index=0, shaft_speed_hz=f_s, shaft_angle_rad=0.0,
                          interval_s=DUR)


def _analyze(block, f_s=F_S, baseline=None):
    return analyze(block, bearing=JIS, shaft=_shaft(f_s), config=AnalyzerConfig(window_s=4.0),
                   baseline=baseline)


def test_levels_are_the_line_amplitudes_of_every_channel():
    """Amplitude-correct per channel and harmonic, off-bin lines included (Hann, Grandke)."""
    b = _record([4e-6, 1e-6, 3e-7], [1e-7, 5e-7, 2e-7])
    fvc = JIS.frequencies(F_S).vc_hz  # 77.1 Hz: 0.42 bin off a 0.25 Hz bin centre
    spec = amplitude_spectrum(b.samples, FS, nperseg=int(4 * FS))
    lv = vc_harmonic_levels(spec, b.channel_names, fvc, n_harmonics=4, measured=True,
                            slip=0.02, floor_width_bins=31, min_snr=6.0,
                            dynamic_range_db=60.0, fmax_hz=1000.0)
    for ch, want in (("disc_x", [4e-6, 1e-6, 3e-7]), ("disc_y", [1e-7, 5e-7, 2e-7])):
        assert sorted(lv[ch]) == [1, 2, 3]  # 4VC is noise: not a line
        for q, a in enumerate(want, 1):
            assert lv[ch][q] == pytest.approx(a, rel=0.01)


def test_levels_respect_floor_and_dynamic_range():
    b = _record([1e-5, 5e-9], [1e-5, 0.0], noise=1e-9)
    spec = amplitude_spectrum(b.samples, FS, nperseg=int(4 * FS))
    fvc = JIS.frequencies(F_S).vc_hz
    kw = dict(n_harmonics=2, measured=True, slip=0.02, floor_width_bins=31, min_snr=6.0,
              fmax_hz=1000.0)
    wide = vc_harmonic_levels(spec, b.channel_names, fvc, dynamic_range_db=100.0, **kw)
    narrow = vc_harmonic_levels(spec, b.channel_names, fvc, dynamic_range_db=60.0, **kw)
    assert 2 in wide["disc_x"] and 2 not in wide["disc_y"]  # -66 dB line above its floor
    assert 2 not in narrow["disc_x"]  # … but outside a 60 dB sensor range


def test_a_rise_on_the_quiet_axis_is_outer_race_waviness():
    """The loud axis hardly changes (+0.6 dB), the quiet one rises 20 dB: the rotating
    waviness force of N = Nb ± 1 at f_vc (module docstring)."""
    healthy = _analyze(_record([4e-6, 1e-6], [1e-7, 5e-7]))
    assert healthy.faults == []
    base = VcBaseline.from_diagnosis(healthy, source="healthy run")
    wavy = _analyze(_record([4.3e-6, 1e-6], [1e-6, 5e-7]), baseline=base)
    top = wavy.faults[0]
    assert top.type is FaultType.OUTER_RACE_WAVINESS
    assert top.rule_score > 0.9
    assert "VC +20.0 dB (disc_y)" in top.evidence
    assert "N = 7 or 9" in top.evidence and "healthy run" in top.evidence
    # the healthy record against its own baseline: nothing
    assert _analyze(_record([4e-6, 1e-6], [1e-7, 5e-7], seed=5), baseline=base).faults == []


def test_rise_below_the_alarm_is_quiet():
    base = VcBaseline.from_diagnosis(_analyze(_record([4e-6, 1e-6], [1e-7, 5e-7])))
    rise_db = TH.baseline_rise_db - 0.5
    d = _analyze(_record([4e-6, 1e-6], [1e-7 * 10 ** (rise_db / 20), 5e-7]), baseline=base)
    assert d.faults == []


def test_baseline_at_another_speed_or_quantity_is_not_used_and_says_why():
    base = VcBaseline.from_diagnosis(_analyze(_record([4e-6, 1e-6], [1e-7, 5e-7])))
    f_far = F_S * 1.05
    d = _analyze(_record([4e-6, 1e-6], [1e-6, 5e-7], f_s=f_far), f_s=f_far, baseline=base)
    assert d.faults == []
    assert any("1500 rpm" in n and "5.0 % off" in n for n in d.notes), d.notes
    lv = {"disc_y": {1: 1e-6}}
    vel = VcBaseline(shaft_hz=F_S, quantity=Quantity.VELOCITY, levels={"disc_y": {1: 1e-7}})
    hyp, note = outer_waviness_hypothesis(lv, vel, shaft_hz=F_S, quantity=Quantity.DISPLACEMENT,
                                          n_balls=8, th=TH, speed_tol=0.02)
    assert hyp is None and "velocity" in note
    other = VcBaseline(shaft_hz=F_S, quantity=Quantity.DISPLACEMENT, levels={"acc_1": {1: 1.0}})
    hyp, note = outer_waviness_hypothesis(lv, other, shaft_hz=F_S,
                                          quantity=Quantity.DISPLACEMENT, n_balls=8, th=TH,
                                          speed_tol=0.02)
    assert hyp is None and "no channel in common" in note


def test_confidence_follows_the_documented_law():
    base = VcBaseline(shaft_hz=F_S, quantity=Quantity.DISPLACEMENT, levels={"y": {1: 1e-7}})
    hyp, _ = outer_waviness_hypothesis({"y": {1: 1e-6}}, base, shaft_hz=F_S,
                                       quantity=Quantity.DISPLACEMENT, n_balls=8, th=TH,
                                       speed_tol=0.02)
    x, c = 20.0 - 6.0 + 3.0, 20.0
    want = (1 - math.exp(-x / TH.excess_scale_db)) * (1 - math.exp(-c / TH.contrast_scale_db))
    assert hyp.confidence == pytest.approx(want)
    assert hyp.severity == pytest.approx(0.5)


def test_outer_waviness_yields_to_a_fault_with_lines_of_its_own():
    wavy = Hypothesis(FaultType.OUTER_RACE_WAVINESS, 1.0, 0.5, "VC +20 dB")
    loose = Hypothesis(FaultType.EXCESSIVE_CLEARANCE, 0.7, 0.5, "1X dominant")
    out = merge_hypotheses([[wavy, loose]], TH)
    assert [h.type for h in out] == [FaultType.EXCESSIVE_CLEARANCE,
                                     FaultType.OUTER_RACE_WAVINESS]
    assert out[1].confidence == pytest.approx(0.3)
    assert "excessive_clearance explains" in out[1].evidence
    alone = merge_hypotheses([[wavy]], TH)
    assert alone[0].confidence == 1.0


@pytest.mark.parametrize(("kwargs", "name"), [
    (dict(shaft_hz=0.0, quantity=Quantity.DISPLACEMENT, levels={"x": {1: 1.0}}), "shaft_hz"),
    (dict(shaft_hz=25.0, quantity=2, levels={"x": {1: 1.0}}), "quantity"),
    (dict(shaft_hz=25.0, quantity=Quantity.DISPLACEMENT, levels={"x": {0: 1.0}}), r"x\[0\]"),
    (dict(shaft_hz=25.0, quantity=Quantity.DISPLACEMENT, levels={"x": {1: math.nan}}),
     r"x\[1\]"),
    (dict(shaft_hz=25.0, quantity=Quantity.DISPLACEMENT, levels={}), "levels"),
])
def test_baseline_validation_names_the_value(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        VcBaseline(**kwargs)


def test_fluid_film_diagnosis_cannot_be_a_baseline():
    b = _record([4e-6], [1e-7])
    d = analyze(b, bearing=JIS, shaft=_shaft(), config=AnalyzerConfig(window_s=4.0,
                                                                       fluid_film=True))
    with pytest.raises(ParameterError, match="VC line"):
        VcBaseline.from_diagnosis(d)


def test_a_healthy_run_without_a_vc_line_is_a_baseline_with_a_note():
    """A rolling-bearing run whose VC line lies below the sensor noise (here: none at all)
    was refused with ParameterError (the benchmark's healthy twins crashed on it); it makes
    a baseline without levels, and the record is analysed with a note saying so."""
    quiet = _analyze(_record([0.0], [0.0], noise=1e-7))
    assert not any(quiet.vc_levels.values())
    base = VcBaseline.from_diagnosis(quiet, source="quiet.mcap")
    assert not base.has_vc_lines
    d = _analyze(_record([4e-6, 1e-6], [1e-6, 5e-7]), baseline=base)
    assert d.has_verdict
    assert any("baseline has no VC line (quiet.mcap): levels compared without it" in n
               for n in d.notes), d.notes
    assert all(h.type is not FaultType.OUTER_RACE_WAVINESS for h in d.faults)
