"""Tests of fault_analyzer_node.analysis: analyze() on synthetic records, JSON contract."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError, SignalError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

SKF = load_preset("skf6205")
JIS = load_preset("jis6306")
FS = 12000.0


def _block(x, quantity=Quantity.ACCELERATION, fs=FS, names=("DE",)):
    return VibrationBlock(stamp_ns=0, frame_id="s", quantity=quantity, unit="m/s^2",
                          sample_rate_hz=fs, first_sample_index=0, channel_names=names,
                          samples=np.atleast_2d(x))


def _outer_race_record(seed=0, shaft_hz=29.95, slip=0.99, n_s=4.0):
    """Resonance (3.5 kHz) rung at BPFO·slip with 1 % jitter, in noise, plus 1X and 2X."""
    rng = np.random.default_rng(seed)
    n = int(n_s * FS)
    t = np.arange(n) / FS
    rate = SKF.frequencies(shaft_hz).bpfo_hz * slip
    x = 0.8 * rng.standard_normal(n)
    starts = np.cumsum(1 / rate * (1 + 0.01 * rng.uniform(-1, 1, int(rate * n_s) + 1)))
    pulse = np.exp(-np.arange(200) / FS * 1500) * np.sin(2 * np.pi * 3500 * np.arange(200) / FS)
    for t0 in starts[starts < n_s - 0.02]:
        k = int(t0 * FS)
        x[k:k + 200] += 4.0 * pulse
    return x + np.sin(2 * np.pi * shaft_hz * t) + 0.5 * np.sin(4 * np.pi * shaft_hz * t)


def test_outer_race_defect_found_with_evidence_and_json_contract():
    d = analyze(_block(_outer_race_record()), bearing=SKF, shaft_hz=29.95)
    assert d.faults and d.faults[0].type.value == "outer_race_defect"
    assert d.faults[0].rule_score > 0.5 and "BPFO" in d.faults[0].evidence
    out = json.loads(json.dumps(d.as_dict()))
    assert set(out) == {"shaft_hz", "vc_hz", "motion", "faults", "peaks", "bearing",
                        "overall", "iso20816"}  # levels: issue 19, tests/.../test_levels.py
    assert out["vc_hz"] == pytest.approx(3.5848 * 29.95, rel=2e-4)
    assert set(out["faults"][0]) >= {"type", "confidence", "severity", "evidence"}
    assert all(set(p) == {"freq_hz", "amplitude", "label"} for p in out["peaks"])
    assert any(p["label"] == "1X" for p in out["peaks"])
    assert out["bearing"]["name"] == "skf6205"


def test_noise_is_healthy():
    x = np.random.default_rng(4).standard_normal(int(4 * FS))
    d = analyze(_block(x), bearing=SKF, shaft_hz=29.95)
    assert d.faults == [] and d.healthy


def _unbalance_block(a1, *, journal=False):
    """JIS 6306 at 20 Hz: VC line (2 µm) + 1X of amplitude a1 with VC ± 1X sidebands
    (``journal``: the channels are analysed as journal probes from the housing centre)."""
    fs, f_s = 2000.0, 20.0
    t = np.arange(int(20 * fs)) / fs
    fvc = JIS.frequencies(f_s).vc_hz
    rng = np.random.default_rng(2)
    x = (a1 * np.cos(2 * np.pi * f_s * t) + 2e-6 * np.cos(2 * np.pi * fvc * t)
         + 0.5e-6 * np.cos(2 * np.pi * (fvc - f_s) * t)
         + 0.5e-6 * np.cos(2 * np.pi * (fvc + f_s) * t)
         + 1e-8 * rng.standard_normal(t.size))
    y = np.roll(x, 25)
    kp = (np.arange(0, 20 * f_s) / f_s * 1e9).astype(np.int64)
    shaft = ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=kp,
                           first_revolution_index=0, shaft_speed_hz=f_s,
                           shaft_angle_rad=0.0, interval_s=20.0)
    block = _block(np.vstack([x, y]), quantity=Quantity.DISPLACEMENT, fs=fs,
                   names=("disc_x", "disc_y"))
    cfg = AnalyzerConfig(window_s=10.0, journal_channels=("disc_x", "disc_y") if journal else ())
    return analyze(block, bearing=JIS, shaft=shaft, config=cfg)


def test_displacement_unbalance_with_keyphasor_is_unbalance_and_quasi_periodic():
    """VC dominant, 1X with VC ± 1X (docs/model.md §4.2 unbalance): unbalance, quasi-periodic."""
    d = _unbalance_block(1.5e-6)
    assert d.shaft_hz == pytest.approx(20.0)
    assert d.faults[0].type.value == "unbalance"
    assert d.motion.label == "quasi-periodic"


def test_dominant_1x_over_vc_alone_is_unbalance():
    """docs/model.md §4.3/§4.4: the dominant line moved from VC to 1X with a loose bearing,
    but a large unbalance at speed does the same (1X grows with e·ω²): with no subharmonic
    and no irregular motion, dominance alone is unbalance and no clearance is reported."""
    d = _unbalance_block(5e-6)
    assert d.faults[0].type.value == "unbalance"
    assert all(h.type.value != "excessive_clearance" for h in d.faults)

def test_config_validation_and_bad_input():
    with pytest.raises(ParameterError, match="slip"):
        AnalyzerConfig(slip=0.5)
    with pytest.raises(ParameterError, match="window"):
        AnalyzerConfig(window="hann")
    with pytest.raises(SignalError, match="shaft speed"):
        analyze(_block(np.zeros(1000)), bearing=SKF)
    with pytest.raises(SignalError, match="3 shaft turns"):
        analyze(_block(np.zeros(100)), bearing=SKF, shaft_hz=10.0)
    with pytest.raises(SignalError, match="no channel"):
        analyze(_block(np.zeros(12000)), bearing=SKF, shaft_hz=10.0, channel="FE")
    with pytest.raises(ParameterError, match="journal_channels"):
        AnalyzerConfig(journal_channels=("journal_l_x",))


def test_journal_excursion_within_the_nominal_gap_keeps_a_dominant_1x_as_unbalance():
    """The block of the clearance test with journal probes that stay near the centre (a 1X
    orbit of 5 µm in a 20 µm gap): the gap is nominal, so the dominant 1X is unbalance."""
    d = _unbalance_block(5e-6, journal=True)
    assert d.faults[0].type.value == "unbalance"
    assert all(h.type.value != "excessive_clearance" for h in d.faults)


def test_merge_prefers_localized_defect_over_waviness_of_same_component():
    from fault_analyzer_node.analysis import merge_hypotheses
    from fault_analyzer_node.classify import ClassifierThresholds, FaultType, Hypothesis

    th = ClassifierThresholds()
    wavy = Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.9, 0.5, "lines", wave_order=9)
    spall = Hypothesis(FaultType.INNER_RACE_DEFECT, 0.7, 0.5, "SES")
    unb = Hypothesis(FaultType.UNBALANCE, 0.1, 0.1, "1X")
    out = merge_hypotheses([[wavy, unb], [spall]], th)
    assert [h.type for h in out] == [FaultType.INNER_RACE_DEFECT, FaultType.INNER_RACE_WAVINESS]
    assert out[1].confidence == pytest.approx(0.9 * 0.3)


def test_line_power_fraction_and_vc_levels():
    from fault_analyzer_node.analysis import line_power_fraction
    from fault_analyzer_node.spectra import amplitude_spectrum

    t = np.arange(10000) / 1000.0
    s = amplitude_spectrum(np.sin(2 * np.pi * 50 * t), 1000.0)
    assert line_power_fraction(s, 0, np.array([50.0])) == pytest.approx(1.0, abs=1e-6)
    noise = amplitude_spectrum(np.random.default_rng(0).standard_normal(10000), 1000.0)
    assert line_power_fraction(noise, 0, np.array([50.0])) < 0.01
    d = _unbalance_block(1.5e-6)
    assert d.vc_levels["disc_x"][1] == pytest.approx(2e-6, rel=0.02)
    assert d.vc_levels["disc_y"][1] == pytest.approx(2e-6, rel=0.02)


def test_line_fraction_without_the_section_harmonics():
    """A strong 1X hides a broadband rest in the plain line fraction; leaving out the shaft
    harmonics (constant at a once-per-turn section) shows it; an incommensurate line stays
    a line."""
    from fault_analyzer_node.analysis import line_power_fraction
    from fault_analyzer_node.peaks import find_peaks
    from fault_analyzer_node.spectra import amplitude_spectrum

    fs, f_s = 2000.0, 25.0
    t = np.arange(int(20 * fs)) / fs
    rng = np.random.default_rng(3)
    one_x = np.cos(2 * np.pi * f_s * t)
    for rest, low in ((0.05 * rng.standard_normal(t.size), True),
                      (0.05 * np.cos(2 * np.pi * 3.0846 * f_s * t), False)):
        amp = amplitude_spectrum(one_x + rest, fs)
        peaks = find_peaks(amp, min_snr=4.0).freq
        assert line_power_fraction(amp, 0, peaks) > 0.9
        frac = line_power_fraction(amp, 0, peaks, harmonics_of_hz=f_s)
        assert (frac < 0.2) if low else (frac > 0.9)
    # nothing but shaft harmonics: 1
    amp = amplitude_spectrum(one_x + 0.3 * np.cos(4 * np.pi * f_s * t), fs)
    assert line_power_fraction(amp, 0, find_peaks(amp).freq, harmonics_of_hz=f_s) == 1.0


def test_merge_waviness_yields_to_an_impulsive_defect_of_any_component():
    """A periodic impact train makes harmonic combs every line-family rule can match: an
    outer-race spall proven by the envelope scales an inner-race or ball waviness too."""
    from fault_analyzer_node.analysis import merge_hypotheses
    from fault_analyzer_node.classify import ClassifierThresholds, FaultType, Hypothesis

    th = ClassifierThresholds()
    wavy = Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.98, 0.5, "lines", wave_order=18)
    ball = Hypothesis(FaultType.BALL_WAVINESS, 0.35, 0.5, "lines", wave_order=2)
    spall = Hypothesis(FaultType.OUTER_RACE_DEFECT, 0.6, 0.5, "SES")
    out = merge_hypotheses([[wavy, ball], [spall]], th)
    assert out[0].type is FaultType.OUTER_RACE_DEFECT
    by = {h.type: h for h in out}
    assert by[FaultType.INNER_RACE_WAVINESS].confidence == pytest.approx(0.98 * 0.4)
    assert FaultType.BALL_WAVINESS not in by  # 0.35 × 0.4 is below the report confidence
    assert "outer_race_defect" in by[FaultType.INNER_RACE_WAVINESS].evidence


def test_missing_vc_line_is_evidence_of_absence_not_a_stand_in():
    """1X alone (no VC line above the floor) with a subharmonic: the 1X/VC comparison is the
    bound from the 1X line's excess over the detection limit, and the evidence says so (no
    '40 dB … vs 0' stand-in)."""
    from fault_analyzer_node.classify import ClassifierThresholds, LabelledPeak
    from fault_analyzer_node.classify import classify_distributed as cd
    from fault_analyzer_node.families import kinematic_lines
    from fault_analyzer_node.motion import Motion, MotionKind

    lines = {ln.label: ln for ln in kinematic_lines(10.0, SKF, fmax_hz=100.0)}
    th = ClassifierThresholds()
    half = LabelledPeak(5.0, 2e-6, 200.0, "X/2", lines["X/2"])
    kw = {"shaft_hz": 10.0, "bearing": SKF, "resolution_hz": 0.1, "slip": 0.02,
          "motion": Motion(MotionKind.PERIODIC, 2), "th": th}
    one_x = LabelledPeak(10.0, 1e-5, 600.0, "1X", lines["1X"])  # SNR 600: 40 dB over 6
    clear = [h for h in cd([one_x, half], **kw) if h.type.value == "excessive_clearance"]
    assert clear and "no VC line above the floor" in clear[0].evidence
    assert "≥ 40.0 dB" in clear[0].evidence and "vs 0)" not in clear[0].evidence
    weak = cd([LabelledPeak(10.0, 1e-5, 12.0, "1X", lines["1X"]), half], **kw)
    cw = [h for h in weak if h.type.value == "excessive_clearance"]
    assert cw and "≥ 6.0 dB" in cw[0].evidence

def test_fused_records_share_the_journal_excursion():
    """With journal probes the clearance is measured once, on the displacement record, and
    the velocity record's rules use it: a 20 µm 1X orbit in a 20 µm gap is a nominal gap,
    and the velocity record (whose own samples cannot tell) says so in its unbalance
    evidence; without the shared measurement it cannot."""
    from fault_analyzer_node.analysis import analyze_samples

    fs, f_s, a1 = 2000.0, 20.0, 2e-5
    t = np.arange(int(20 * fs)) / fs
    fvc = JIS.frequencies(f_s).vc_hz
    lines = ((a1, f_s), (2e-6, fvc), (0.5e-6, fvc - f_s), (0.5e-6, fvc + f_s))
    x = sum(a * np.cos(2 * np.pi * f * t) for a, f in lines)
    v = sum(-a * 2 * np.pi * f * np.sin(2 * np.pi * f * t) for a, f in lines)
    rng = np.random.default_rng(3)
    x = x + 1e-8 * rng.standard_normal(t.size)
    v = v + 1e-6 * rng.standard_normal(t.size)
    kp = (np.arange(0, 20 * f_s) / f_s * 1e9).astype(np.int64)
    shaft = ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=kp,
                           first_revolution_index=0, shaft_speed_hz=f_s,
                           shaft_angle_rad=0.0, interval_s=20.0)
    names = ("disc_x", "disc_y")
    xy = np.vstack([x, np.roll(x, 25)])
    vel = _block(np.vstack([v, np.roll(v, 25)]), quantity=Quantity.VELOCITY, fs=fs,
                 names=names)
    cfg = AnalyzerConfig(window_s=10.0, journal_channels=names)
    kw = {"quantity": Quantity.VELOCITY, "channel_names": names, "shaft_hz": f_s,
          "bearing": JIS, "config": cfg}
    alone = analyze_samples(vel.samples, fs, **kw)
    assert all("nominal gap" not in h.evidence for h in alone.faults)
    shared = analyze_samples(vel.samples, fs, journal_excursion=float(
        np.quantile(np.hypot(xy[0], xy[1]), 0.99)), **kw)
    unb = [h for h in shared.faults if h.type.value == "unbalance"]
    assert unb and "nominal gap" in unb[0].evidence
    disp = _block(xy, quantity=Quantity.DISPLACEMENT, fs=fs, names=names)
    fused = analyze([disp, vel], bearing=JIS, shaft=shaft, config=cfg)
    assert fused.faults[0].type.value == "unbalance" and "nominal gap" in fused.faults[0].evidence


def test_envelope_baseline_serves_only_its_own_channel():
    """A healthy run's envelope levels describe the sensor they were measured on: levels of
    another channel do not hide a defect on the analysis channel (h4: a ball spall seen on
    a journal accelerometer was hidden by the disc channel's healthy levels), while levels
    of the same channel still do. (The analysis channel is then scored without the outer
    family, which only a baseline can judge: BPFO = f_vc is every loaded bearing's.)"""
    from fault_analyzer_node.vc_baseline import VcBaseline

    fr = SKF.frequencies(29.95)
    x = _outer_race_record(seed=3, slip=fr.bpfi_hz / fr.bpfo_hz)  # impacts at BPFI
    quiet = 0.2 * np.random.default_rng(5).standard_normal(x.size)
    block = _block(np.vstack([x, quiet]), names=("DE", "FE"))
    high = {v: {"outer_race_defect": 80.0, "inner_race_defect": 80.0, "ball_defect": 80.0}
            for v in ("raw", "cpw", "kurtogram")}

    def call(channel):
        base = VcBaseline(shaft_hz=29.95, quantity=Quantity.ACCELERATION, levels={},
                          channel=channel, envelope_db=high)
        d = analyze(block, bearing=SKF, shaft_hz=29.95, baseline=base)
        return [h.type.value for h in d.faults]

    assert call("FE")[:1] == ["inner_race_defect"]
    assert "inner_race_defect" not in call("DE")


def _spall_beside_many_lines(seed: int = 3, shaft_hz: float = 25.0, fs: float = 2048.0,
                             n_s: float = 8.0) -> VibrationBlock:
    """h5: a displacement record of a balanced-enough rotor whose VC harmonics q·f_vc
    (q ≤ 8) and their unbalance torus lines q·f_vc ± m·f_s (m ≤ 3) are 57 lines stronger
    than any line of a spalled ball's flat comb 2h·BSF + k·FTF (h ≤ 6, |k| ≤ 2), in 0.01 %
    noise (JIS 6306)."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(n_s * fs)) / fs
    fr = JIS.frequencies(shaft_hz)
    x = 2.0 * np.sin(2 * np.pi * shaft_hz * t)
    for q in range(1, 9):
        x += (1.0 / q) * np.sin(2 * np.pi * q * fr.vc_hz * t + q)
        for m in (1, 2, 3):
            for s in (-1, 1):
                x += (0.3 / q) * np.sin(2 * np.pi * abs(q * fr.vc_hz + s * m * shaft_hz) * t
                                        + 0.7 * m + s)
    for h in range(1, 7):
        for k in range(-2, 3):
            x += 0.02 * np.sin(2 * np.pi * (2 * h * fr.bsf_hz + k * fr.ftf_hz) * t + h - k)
    x = 1e-6 * (x + 1e-4 * rng.standard_normal(t.size))
    return VibrationBlock(stamp_ns=0, frame_id="s", quantity=Quantity.DISPLACEMENT, unit="m",
                          sample_rate_hz=fs, first_sample_index=0, channel_names=("disc_x",),
                          samples=x[None, :])


def test_comb_rules_see_every_line_above_the_detection_limit_not_the_40_strongest():
    """h5: the 40 strongest peaks of this record are the VC harmonics, the torus lines and
    1X; the spalled ball's comb 2…12·BSF lies below all of them but far above the floor. The
    comb rules read every peak down to the detection limit (``comb_max_peaks``), so the
    spall is found; with the comb rules held to the 40 strongest it is missed (the ball
    spall of simulated displacement-only runs was called ball waviness 1.00 so)."""
    import dataclasses

    block = _spall_beside_many_lines()
    cfg = AnalyzerConfig(window_s=4.0)
    d = analyze(block, bearing=JIS, shaft_hz=25.0, config=cfg)
    assert len(d.peaks) == cfg.max_peaks  # the report keeps the 40 strongest
    ball = {h.type.value: h for h in d.faults if h.type.value.startswith("ball")}
    assert "ball_defect" in ball, [(h.type.value, h.confidence) for h in d.faults]
    assert "2, 4, 6, 8, 10, 12·BSF" in ball["ball_defect"].evidence
    wavy = ball.get("ball_waviness")
    assert wavy is None or ball["ball_defect"].confidence > wavy.confidence
    capped = dataclasses.replace(cfg, thresholds=dataclasses.replace(
        cfg.thresholds, comb_max_peaks=cfg.max_peaks))
    d40 = analyze(block, bearing=JIS, shaft_hz=25.0, config=capped)
    assert all(h.type.value != "ball_defect" for h in d40.faults)
