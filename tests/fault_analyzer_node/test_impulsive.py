"""Tests of fault_analyzer_node.impulsive: impacts against smooth modulation and noise."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.impulsive import Impulsiveness, measure_impulsiveness
from rotorcm.errors import SignalError
from rotorcm.signals import Quantity

FS = 12000.0
N = int(4 * FS)
T = np.arange(N) / FS
BPFO = 107.4  # Hz (SKF 6205 at 1797 rpm)


def spall_train(rate_hz=BPFO, f_res=3200.0, decay=900.0, seed=0, noise=0.2):
    """A force step every 1/rate s ringing a 3.2 kHz resonance, with white noise."""
    rng = np.random.default_rng(seed)
    pulses = np.zeros(N)
    pulses[np.round(np.arange(0.0, N / FS, 1.0 / rate_hz) * FS).astype(int)] = 1.0
    tk = T[: int(0.02 * FS)]
    x = np.convolve(pulses, np.exp(-tk * decay) * np.sin(2 * np.pi * f_res * tk))[:N]
    return x + noise * np.std(x) * rng.standard_normal(N)


def waviness_like(rate_hz=BPFO, seed=0, noise=0.2):
    """The same resonance carrier fully and smoothly (sinusoidally) modulated at the rate,
    plus strong low-frequency lines: periodic at BPFO but without impacts."""
    rng = np.random.default_rng(seed)
    carrier = np.sin(2 * np.pi * 3200.0 * T)
    x = (1.0 + np.cos(2 * np.pi * rate_hz * T)) * carrier
    x += 5.0 * np.sin(2 * np.pi * 29.9 * T) + 2.0 * np.sin(2 * np.pi * rate_hz * T)
    return x + noise * rng.standard_normal(N)


def test_impact_train_is_impulsive():
    imp = measure_impulsiveness(spall_train(), FS, quantity=Quantity.ACCELERATION,
                                min_bandwidth_hz=500.0)
    assert isinstance(imp, Impulsiveness)
    assert imp.spectral_kurtosis > 3.0
    assert imp.kurtosis > 3.0
    assert imp.crest_factor > 6.0
    lo, hi = imp.band_hz
    assert hi - lo >= 500.0
    assert imp.factor(1.0) > 0.95


def test_smooth_modulation_and_noise_are_not_impulsive():
    smooth = measure_impulsiveness(waviness_like(), FS, quantity=Quantity.VELOCITY,
                                   min_bandwidth_hz=500.0)
    assert smooth.spectral_kurtosis < 0.5
    assert smooth.crest_factor < 5.0
    noise = np.random.default_rng(1).standard_normal(N)
    gauss = measure_impulsiveness(noise, FS, quantity=Quantity.ACCELERATION,
                                  min_bandwidth_hz=500.0)
    assert abs(gauss.spectral_kurtosis) < 0.2
    assert abs(gauss.kurtosis) < 0.3
    assert gauss.factor(1.0) < 0.2


def test_impulsiveness_text_and_errors():
    imp = measure_impulsiveness(spall_train(), FS, quantity=Quantity.VELOCITY,
                                min_bandwidth_hz=500.0)
    assert imp.text().startswith("velocity band ")
    with pytest.raises(SignalError):
        measure_impulsiveness(np.full(1000, np.nan), FS, quantity=Quantity.VELOCITY)


SKF = None


def _skf():
    from rotorcm.bearings import load_preset

    global SKF
    SKF = SKF or load_preset("skf6205")
    return SKF


def _defect_signal(kind: str, impulsive: bool, seed: int = 4):
    """Acceleration of a defect at its rate (SKF 6205, 29.95 Hz): impacts ringing a 3.2 kHz
    resonance (a spall, struck with 1 % slip jitter) or the same carrier smoothly modulated at
    the rate (waviness-like), with the defect's modulation: none (outer race), 1X (inner race,
    the load zone seen by the rotating ring), FTF (ball, once per cage turn)."""
    fr = _skf().frequencies(29.95)
    rate, mod = {"outer": (fr.bpfo_hz, 0.0), "inner": (fr.bpfi_hz, 29.95),
                 "ball": (2 * fr.bsf_hz, fr.ftf_hz)}[kind]
    rng = np.random.default_rng(seed)
    gain = np.ones(N) if mod == 0 else 0.5 * (1 + np.cos(2 * np.pi * mod * T))
    if impulsive:
        pulses = np.zeros(N)
        # the strikes jitter by the balls' random slip (1 %, Randall & Antoni 2011 §2.2):
        # a measured spall is no line spectrum, its comb survives pre-whitening (h2)
        dt = (1.0 + 0.01 * rng.standard_normal(int(N / FS * rate) + 1)) / rate
        idx = np.round(np.concatenate(([0.0], np.cumsum(dt))) * FS).astype(int)
        idx = idx[idx < N]
        pulses[idx] = gain[idx]
        tk = T[: int(0.02 * FS)]
        x = np.convolve(pulses, np.exp(-tk * 900.0) * np.sin(2 * np.pi * 3200.0 * tk))[:N]
    else:
        x = gain * (1 + np.cos(2 * np.pi * rate * T)) * np.sin(2 * np.pi * 3200.0 * T)
    return x + 0.3 * np.std(x) * rng.standard_normal(N)


@pytest.mark.parametrize("kind", ["outer", "inner", "ball"])
def test_analyzer_tells_impacts_from_smooth_modulation_at_each_defect_rate(kind):
    """The same defect rate and modulation: impacts are that localized defect, a smooth
    sinusoidal modulation (no impacts, SK ≈ 0) is no localized defect at all."""
    from fault_analyzer_node.analysis import analyze
    from rotorcm.signals import VibrationBlock

    want = {"outer": "outer_race_defect", "inner": "inner_race_defect",
            "ball": "ball_defect"}[kind]

    def diag(impulsive):
        blk = VibrationBlock(stamp_ns=0, frame_id="s", quantity=Quantity.ACCELERATION,
                             unit="m/s^2", sample_rate_hz=FS, first_sample_index=0,
                             channel_names=("a",),
                             samples=_defect_signal(kind, impulsive)[None, :])
        return analyze(blk, bearing=_skf(), shaft_hz=29.95)

    hit = diag(True)
    assert hit.faults and hit.faults[0].type.value == want, hit.faults
    assert hit.faults[0].confidence >= 0.5
    smooth = diag(False)
    assert not any(h.type.value.endswith("_defect") for h in smooth.faults), smooth.faults


def test_impacts_shown_by_kurtosis_or_by_a_broad_comb_in_a_peaked_band():
    from fault_analyzer_node.impulsive import impacts_shown

    assert impacts_shown(2.5, 0, -1.0)  # SK beyond any smooth modulation
    assert impacts_shown(1.0, 4, 2.0)  # noisy impacts: broad comb, peaked band (CWRU IR007)
    assert not impacts_shown(1.0, 2, 2.0)  # 1x and 2x only: a smooth modulation's envelope
    assert not impacts_shown(1.0, 1, 2.0)  # one harmonic: a ball waviness' N·BSF
    assert not impacts_shown(1.0, 4, -1.0)  # beats of discrete lines, not impacts
    assert impacts_shown(1.0, 3, None)


def test_band_level_tells_a_resolved_band_from_a_noise_free_residue():
    """h4: the band's RMS against the record's (dB). Impacts in noise stand within a sensor's
    dynamic range; the same impacts 10⁻⁵ of a strong line in a noise-free record are
    impulsive in their band too, but 80 dB below the record (beyond the 60 dB a sensor
    resolves), so the classifier does not take them as impacts."""
    from fault_analyzer_node.classify import (
        ClassifierThresholds,
        DefectScore,
        FaultType,
        classify_defects,
        impact_certainty,
    )

    x = spall_train()
    loud = measure_impulsiveness(x, FS, quantity=Quantity.ACCELERATION)
    assert -30.0 < loud.band_level_db <= 0.0 and loud.spectral_kurtosis > 2
    t = np.arange(x.size) / FS
    residue = np.sin(2 * np.pi * 30.0 * t) + 1e-5 * spall_train(noise=0.0)
    quiet = measure_impulsiveness(residue, FS, quantity=Quantity.ACCELERATION)
    assert quiet.spectral_kurtosis > 16 and quiet.band_level_db < -60.0
    th = ClassifierThresholds()
    assert impact_certainty(quiet.spectral_kurtosis, 9, th) > 0  # SK alone would say impacts
    views = [DefectScore(v, {FaultType.OUTER_RACE_DEFECT: 15.0, FaultType.INNER_RACE_DEFECT: 2.0,
                             FaultType.BALL_DEFECT: 2.0},
                         comb_count={FaultType.OUTER_RACE_DEFECT: 4})
             for v in ("raw", "cpw", "kurtogram")]
    assert classify_defects(views, th, impulsive=loud, n_balls=9)[0].confidence > 0.5
    gated = classify_defects(views, th, impulsive=quiet, n_balls=9)
    assert all(h.confidence == 0.0 and h.impacts == 0.0 for h in gated)
    assert "dynamic range" in gated[0].evidence
