"""rotorcm.apps.fit: fault sizes from the simulator as the forward model (seeded draws)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.classify import FaultType, Hypothesis
from fault_analyzer_node.offline import rotor_from_custom_data
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.fit import fit_diagnosis, fit_weight, machine_from_custom_data, ranked
from rotorcm.bearings import load_preset
from rotorcm.paths import shared_dir

FS = 10_000.0
RNG = np.random.default_rng(20261216)  # one seeded draw of the operating points


def _diagnose(params: SimParams, journal: bool = False):
    duration = max(4.0, 160.0 / params.speed.shaft_speed_hz)
    chunk = simulate(params, duration, FS, max(0.5, 50.0 / params.speed.shaft_speed_hz))
    disp, _, shaft = chunk_to_records(chunk)
    custom = {"rotorcm.sim_params": params.as_flat_dict(), "rotorcm.model": "ball_bearing"}
    cfg = AnalyzerConfig(window_s=max(1.0, 75.0 / params.speed.shaft_speed_hz),
                         rotor=rotor_from_custom_data(custom),
                         journal_channels=("journal_l_x", "journal_l_y") if journal else ())
    d = analyze(disp, bearing=load_preset("jis6306", radial_gap_m=params.bearing.radial_gap_m),
                shaft=shaft, config=cfg)
    return d, [disp], custom


def _fitted(outcomes, fault: FaultType):
    return next(o for o in outcomes if o.hypothesis.type is fault)


def _as_hypothesis(d, fault: FaultType, order: int | None = None):
    """The diagnosis with ``fault`` as its one hypothesis: the fit is tested on its own,
    whatever the classification rules (tested elsewhere) made of the record."""
    return dataclasses.replace(d, faults=[Hypothesis(fault, 0.9, 0.5, "test", order)])


def test_inner_waviness_amplitude_is_recovered():
    rpm, pmax = float(RNG.uniform(1500, 3600)), float(RNG.uniform(0.6e-6, 3e-6))
    order = int(RNG.choice([7, 9, 11, 13]))
    p = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60, inner_waviness_pmax_m=pmax,
                              inner_waviness_order=order, eccentricity_m=1e-5)
    d, blocks, custom = _diagnose(p)
    identified = next((h.wave_order for h in d.faults if h.wave_order), None)
    # the analyzer's order when it found one (the fit corrects it by ±1), else the true one
    d = _as_hypothesis(d, FaultType.INNER_RACE_WAVINESS, identified or order)
    outcomes, notes = fit_diagnosis(d, blocks, custom)
    assert notes == []
    size = _fitted(outcomes, FaultType.INNER_RACE_WAVINESS).size
    assert size is not None and size.parameter == "inner_waviness_pmax_m"
    assert size.value == pytest.approx(pmax, rel=0.2), (rpm, pmax, order, size)
    assert size.misfit < 2.0 and size.identifiable
    assert _fitted(outcomes, FaultType.INNER_RACE_WAVINESS).order == order


def test_unbalance_eccentricity_is_recovered():
    rpm, e = float(RNG.uniform(1200, 3000)), float(RNG.uniform(40e-6, 150e-6))
    p = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60, eccentricity_m=e)
    d, blocks, custom = _diagnose(p)
    d = _as_hypothesis(d, FaultType.UNBALANCE)
    size = _fitted(fit_diagnosis(d, blocks, custom)[0], FaultType.UNBALANCE).size
    assert size is not None
    assert size.value == pytest.approx(e, rel=0.15), (rpm, e, size)
    assert size.low <= size.value <= size.high


def test_radial_gap_is_recovered_from_the_journal_position():
    rpm, gap = float(RNG.uniform(900, 1800)), float(RNG.uniform(45e-6, 70e-6))
    p = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60, radial_gap_m=gap,
                              eccentricity_m=1e-5)
    d, blocks, custom = _diagnose(p, journal=True)
    d = _as_hypothesis(d, FaultType.EXCESSIVE_CLEARANCE)
    size = _fitted(fit_diagnosis(d, blocks, custom)[0], FaultType.EXCESSIVE_CLEARANCE).size
    assert size is not None and size.parameter == "radial_gap_m"
    assert size.value == pytest.approx(gap, rel=0.1), (rpm, gap, size)


def test_a_measured_record_has_no_machine_model_and_is_not_fitted():
    params, why = machine_from_custom_data({"rotorcm.import": {"source": "cwru"}})
    assert params is None and "no simulator parameters" in why
    params, why = machine_from_custom_data({"rotorcm.model": "gas_journal",
                                            "rotorcm.sim_params": {}})
    assert params is None and "gas_journal" in why


def test_the_machine_model_has_every_fault_zeroed():
    p = SimParams.from_preset("jis6306", inner_waviness_pmax_m=2e-6, outer_spall_depth_m=1e-5,
                              noise_displacement_m=1e-8)
    machine, why = machine_from_custom_data({"rotorcm.sim_params": p.as_flat_dict()})
    assert why == "" and machine is not None
    flat = machine.as_flat_dict()
    assert flat["inner_waviness_pmax_m"] == 0.0 and flat["outer_spall_depth_m"] == 0.0
    assert flat["noise_displacement_m"] == 0.0
    assert flat["radial_gap_m"] == p.as_flat_dict()["radial_gap_m"]


def test_misfit_ranks_hypotheses_without_changing_confidence():
    from fault_analyzer_node.model_fit import SizeEstimate
    from rotorcm.apps.fit import FitOutcome

    a = Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.8, 0.5, "a", 9)
    b = Hypothesis(FaultType.INNER_RACE_DEFECT, 0.7, 0.5, "b")

    def est(m):
        return SizeEstimate("x_m", 1e-6, 1e-6, 1e-6, "m", m, m, True, 10)

    out = ranked([a, b], [FitOutcome(a, est(3.0)), FitOutcome(b, est(0.8))])
    assert out == [b, a] and a.confidence == 0.8
    assert fit_weight(1.0) == 1.0 and fit_weight(0.5) == 1.0
    assert fit_weight(2.0) == pytest.approx(math.exp(-1.5))


def test_cli_fit_json_on_a_simulated_bag_and_skip_on_a_measured_one(tmp_path, capsys):
    from rotorcm.apps.cli.main import main

    bag = tmp_path / "ub"
    assert main(["simulate", "--preset", "jis6306", "--set", "eccentricity_m=9e-5",
                 "--speed-rpm", "2400", "--duration", "4", "--sample-rate", "10000",
                 "--out", str(bag)]) == 0
    capsys.readouterr()
    assert main(["analyze", str(bag), "--fit", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    top = out["faults"][0]
    assert top["type"] == "unbalance"
    assert top["size"]["parameter"] == "eccentricity_m" and top["size"]["unit"] == "m"
    assert top["size"]["value"] == pytest.approx(9e-5, rel=0.15)
    assert top["balance_quality"]["grade"] == "G 40"  # e·Ω = 22.6 mm/s at 2400 rpm
    assert {"misfit", "fit_weight"} <= set(top)

    measured = tmp_path / "cwru"
    record = sorted((shared_dir() / "data" / "cwru").rglob("*.mat"))[0]
    assert main(["import", str(record), "--out", str(measured)]) == 0
    capsys.readouterr()
    assert main(["analyze", str(measured), "--fit", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert all("size" not in f for f in out["faults"])
    if out["faults"]:  # a verdict to size: the reason is given, no model is assumed
        assert any("fit skipped: no machine model" in n for n in out["notes"])


def test_the_best_fit_record_is_the_one_the_misfit_came_from():
    """simulated_record(setting, θ̂) re-runs the fit's forward model at the estimate (the
    report's overlay, issue 16 item 3): its line levels against the measured ones give the
    fit's own residual (the model has no noise, so the run repeats exactly)."""
    from fault_analyzer_node.model_fit import floor_limited, line_levels_db
    from rotorcm.apps.fit import simulated_record

    p = SimParams.from_preset("jis6306", shaft_speed_hz=40.0, eccentricity_m=7e-5)
    d, blocks, custom = _diagnose(p)
    d = _as_hypothesis(d, FaultType.UNBALANCE)
    (o,) = fit_diagnosis(d, blocks, custom)[0]
    s = o.setting
    assert s is not None and s.parameters == ("eccentricity_m",) and s.lines_hz == (40.0,)
    assert s.channel_names == blocks[0].channel_names and s.quantity is blocks[0].quantity
    assert o.best_theta == (o.size.value,)
    rec = simulated_record(s, o.best_theta)
    assert rec.channel_names == blocks[0].channel_names and rec.unit == "m"
    m_line, m_floor = line_levels_db(blocks[0].samples, FS, s.lines_hz, nperseg=s.nperseg)
    sim, _ = line_levels_db(rec.samples, FS, s.lines_hz, nperseg=s.nperseg)
    residual = np.sqrt(np.mean((floor_limited(sim, m_floor) - floor_limited(m_line, m_floor))
                               ** 2))
    # 1e-4 dB: a fitter may report an estimate a rounding away from its last evaluation
    # (2e-7 dB seen); another transient (0.2 s less) or segment count moves it 3e-3–2e-2 dB
    assert residual == pytest.approx(o.size.residual_db, abs=1e-4)
    from rotorcm.errors import ParameterError

    with pytest.raises(ParameterError, match="one value per parameter eccentricity_m"):
        simulated_record(s, (1e-5, 2e-5))
