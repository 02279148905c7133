"""fault_analyzer_node.unbalance: the disc's eccentricity from its force balance."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.unbalance import ROTOR_CHANNELS, RotorModel, estimate_eccentricity
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.bearings import load_preset, load_preset_table
from rotorcm.errors import ParameterError

FS = 8000.0


def _run(preset="jis6306", **updates):
    p = SimParams.from_preset(preset, **updates)
    f_s = p.speed.shaft_speed_hz
    return simulate(p, max(2.0, 60 / f_s), FS, max(0.3, 30 / f_s)), f_s


def _rotor(preset="jis6306"):
    return RotorModel.from_mapping(load_preset_table(preset)["rotor"])


@pytest.mark.parametrize(("preset", "rpm", "e_m", "extra"), [
    ("jis6306", 1500.0, 30e-6, {}),
    ("jis6306", 4800.0, 120e-6, {}),  # the cubic shaft term matters at this deflection
    ("skf6205", 900.0, 15e-6, {"radial_gap_m": 8e-6}),
    ("jis6306", 3000.0, 3e-6, {"radial_gap_m": 70e-6}),  # a loose bearing, small residual
    ("jis6306", 2000.0, 5e-6, {"inner_spall_depth_m": 10e-6}),
])
def test_eccentricity_is_recovered_from_the_simulated_response(preset, rpm, e_m, extra):
    """The forward 1X of the disc equation's left-hand side is m_d e ω² exactly (the other
    faults force the journals, at other frequencies): e to 2 % at any speed, gap and fault."""
    chunk, f_s = _run(preset, shaft_speed_hz=rpm / 60, eccentricity_m=e_m, **extra)
    est = estimate_eccentricity(chunk.displacement, chunk.channel_names, FS, f_s,
                                _rotor(preset))
    assert est is not None
    assert est.eccentricity_m == pytest.approx(e_m, rel=0.02)
    assert est.grade_mm_s == pytest.approx(e_m * 2 * np.pi * f_s * 1e3, rel=0.02)


def test_noise_averages_out_and_missing_channels_give_no_estimate():
    chunk, f_s = _run(shaft_speed_hz=40.0, eccentricity_m=20e-6)
    x = chunk.displacement
    noisy = x + 0.05 * x.std(axis=1, keepdims=True) * np.random.default_rng(1).standard_normal(
        x.shape)
    est = estimate_eccentricity(noisy, chunk.channel_names, FS, f_s, _rotor())
    assert est.eccentricity_m == pytest.approx(20e-6, rel=0.05)
    assert estimate_eccentricity(x[:2], ROTOR_CHANNELS[:2], FS, f_s, _rotor()) is None
    with pytest.raises(ParameterError, match="channels"):
        estimate_eccentricity(x, chunk.channel_names, FS, f_s, _rotor(), channels=("a",))
    with pytest.raises(ParameterError, match="disc_mass_kg"):
        RotorModel(disc_mass_kg=0.0, shaft_stiffness_n_per_m=1e7)
    assert RotorModel.from_mapping({"n_balls": 8}) is None


def test_residual_unbalance_below_the_alarm_is_not_a_fault():
    """Healthy machine with a 6 µm residual at 4500 rpm (1X line clearly present): judged
    from its lines alone it is an unbalance; measured, it is below the 10 µm alarm and the
    eccentricity is reported in the JSON. A 40 µm one is reported with e in the evidence."""
    bearing = load_preset("jis6306")
    for e_m, want in ((6e-6, False), (40e-6, True)):
        chunk, _ = _run(shaft_speed_hz=75.0, eccentricity_m=e_m)
        disp, _, shaft = chunk_to_records(chunk)
        cfg = AnalyzerConfig(window_s=1.0)
        lines_only = analyze(disp, bearing=bearing, shaft=shaft, config=cfg)
        assert lines_only.faults and lines_only.faults[0].type.value == "unbalance"
        d = analyze(disp, bearing=bearing, shaft=shaft,
                    config=dataclasses.replace(cfg, rotor=_rotor()))
        assert d.as_json()["unbalance"]["eccentricity_m"] == pytest.approx(e_m, rel=0.02)
        unb = [h for h in d.faults if h.type.value == "unbalance"]
        assert bool(unb) is want
        if want:
            assert "disc eccentricity " in unb[0].evidence and "G 19 at 4500 rpm" in unb[0].evidence
