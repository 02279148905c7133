"""rotorcm.apps.fit: fault sizes from the simulator as the forward model (seeded draws)."""

from __future__ import annotations

import dataclasses
import json
import math
import sys

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.classify import FaultType, Hypothesis
from fault_analyzer_node.offline import rotor_from_custom_data
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.fit import (
    fit_diagnosis,
    fit_weight,
    inner_waviness_orders,
    machine_from_custom_data,
    raised_lines,
    ranked,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError
from rotorcm.paths import shared_dir
from rotorcm.signals import Quantity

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


def _fit_outer_waviness_without_order(rpm: float, pmax: float, order: int):
    """Simulate an outer-race waviness (JIS 6306) and fit it as an outer-race waviness whose
    order the analyzer did not give; assert the order found and the amplitude within 20 %.
    Returns the fit's outcome, the diagnosis (with that one hypothesis), the blocks and the
    custom data."""
    p = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60, outer_waviness_pmax_m=pmax,
                              outer_waviness_order=order, eccentricity_m=1e-5)
    d, blocks, custom = _diagnose(p)
    d = _as_hypothesis(d, FaultType.OUTER_RACE_WAVINESS, None)
    (o,), notes = fit_diagnosis(d, blocks, custom)
    assert notes == [] and o.size is not None, o.reason
    assert o.order == order, (rpm, pmax, o.order, o.size)
    assert o.size.value == pytest.approx(pmax, rel=0.2), (rpm, pmax, o.size)
    return o, d, blocks, custom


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


def _fit_outer_spall(rpm: float, depth: float, width: float):
    """Simulate an outer-race spall (JIS 6306, displacement + acceleration, ≥ 160 turns after
    a 50-turn transient), analyse it, and fit it as an outer-race defect: ``(outcome,
    notes)``."""
    shaft_hz = rpm / 60
    p = SimParams.from_preset("jis6306", shaft_speed_hz=shaft_hz, outer_spall_depth_m=depth,
                              outer_spall_width_rad=width, eccentricity_m=1e-5)
    chunk = simulate(p, max(4.0, 160.0 / shaft_hz), FS, max(0.5, 50.0 / shaft_hz),
                     with_acceleration=True)
    disp, _, shaft = chunk_to_records(chunk)
    acc = dataclasses.replace(disp, quantity=Quantity.ACCELERATION, unit="m/s^2",
                              samples=chunk.acceleration)
    d = analyze([disp, acc], bearing=load_preset("jis6306"), shaft=shaft,
                config=AnalyzerConfig(window_s=max(1.0, 75.0 / shaft_hz)))
    d = _as_hypothesis(d, FaultType.OUTER_RACE_DEFECT)
    (o,), notes = fit_diagnosis(d, [disp, acc], {"rotorcm.sim_params": p.as_flat_dict()})
    return o, notes


def test_spall_depth_and_width_are_recovered_jointly():
    """A spall's depth sets the height of its impulses, its width their duration (the
    harmonic roll-off): both are fitted (2-D bounded least squares). An outer-race spall in
    the load zone shallower than the loaded ball's deflection (≈ 3 µm on the JIS 6306 at
    its preset gap; deeper, the ball leaves the race whatever the depth and only a lower
    bound is identifiable): three trial draws of this range were recovered within 2 %
    (depth) and 1 % (width); 15 % leaves room for the analyzer's record and the
    forward model's shorter transient."""
    rpm = float(RNG.uniform(1200, 2400))
    depth, width = float(RNG.uniform(1e-6, 2.5e-6)), float(RNG.uniform(0.04, 0.1))
    o, notes = _fit_outer_spall(rpm, depth, width)
    assert notes == [] and o.size is not None and o.size.identifiable
    # the reported size is the width; the depth is the nuisance beside it
    w = o.size
    assert w.parameter == "outer_spall_width_rad" and w.unit == "rad"
    assert w.value == pytest.approx(width, rel=0.15), (rpm, depth, width, w)
    (dep,) = o.nuisance
    assert dep.parameter == "outer_spall_depth_m" and dep.identifiable
    assert dep.value == pytest.approx(depth, rel=0.15), (rpm, depth, width, dep)
    # the 90 % intervals hold the truth
    assert dep.low <= depth <= dep.high and w.low <= width <= w.high
    size = o.as_dict()["size"]
    assert size["parameter"] == "outer_spall_width_rad"
    assert size["depth"]["bounded_below"] is False
    assert size["depth"]["value"] == pytest.approx(depth, rel=0.15)
    assert o.best_theta == (w.value, dep.value)
    assert o.setting is not None and o.setting.parameters == ("outer_spall_width_rad",
                                                             "outer_spall_depth_m")


def test_a_deep_spall_reports_its_width_and_a_lower_bound_on_its_depth():
    """A spall far deeper than the loaded ball's deflection (20 µm against ≈ 3 µm on the
    JIS 6306): the ball drops in and rides over the edges whatever the depth, so the
    response saturates in depth while the entry/exit events fix the width (Sawalhi &
    Randall 2008). The width is the reported size, recovered within 20 % (the benchmark's
    tolerance); the depth is a one-sided bound ``≥ x`` below the truth."""
    rpm, depth, width = 1800.0, 20e-6, float(RNG.uniform(0.05, 0.12))
    o, notes = _fit_outer_spall(rpm, depth, width)
    assert notes == [] and o.size is not None
    assert o.size.parameter == "outer_spall_width_rad"
    assert o.size.value == pytest.approx(width, rel=0.2), (width, o.size)
    assert o.size.low <= width <= o.size.high, (width, o.size)
    dep = o.depth
    assert dep is not None and dep["bounded_below"] is True, dep
    assert dep["value"] <= depth and dep["value"] == dep["low"]
    # arc length on the outer race: width x the race's contact radius
    b = load_preset("jis6306")
    arc = o.as_dict()["size"]["arc_length_m"]
    assert arc == pytest.approx(o.size.value * 0.5 * b.outer_race_contact_diameter_m)
    text = o.size_text()
    assert "outer_spall_width (mrad)" in text and "mm" in text and "depth ≥" in text, text


def test_search_bounds_come_from_the_simulators_paramspec_ranges():
    from rotor_sim_node.models import model_param_specs
    from rotorcm.apps.fit import RECIPES, SPAN_DECADES, spec_parameter

    specs = {s.name: s for s in model_param_specs()}
    machine = SimParams.from_preset("jis6306")
    for fault, recipe in RECIPES.items():
        for q in recipe.searched(machine):
            spec = specs[q.name]
            assert q.high == spec.hi, (fault, q)
            expected_low = spec.lo if spec.lo else spec.hi * 10.0 ** -SPAN_DECADES
            assert q.low == pytest.approx(expected_low), (fault, q)
            assert q.unit == spec.unit
    # narrowing never widens beyond the simulator's range; unknown names are refused
    q = spec_parameter("radial_gap_m", low=1e-6, high=1.0)
    assert (q.low, q.high) == (1e-6, specs["radial_gap_m"].hi)
    with pytest.raises(ParameterError, match="parameter"):
        spec_parameter("no_such_parameter_m")


def test_a_diverging_forward_model_gives_a_note_not_an_exception(monkeypatch):
    import rotorcm.apps.fit as fit
    from rotor_sim_node.chunk import SimulationError

    p = SimParams.from_preset("jis6306", shaft_speed_hz=30.0, eccentricity_m=5e-5)
    chunk = simulate(p, 3.0, FS, 0.5)
    disp, _, shaft = chunk_to_records(chunk)
    d = _as_hypothesis(analyze(disp, bearing=load_preset("jis6306"), shaft=shaft,
                               config=AnalyzerConfig(window_s=1.0)), FaultType.UNBALANCE)

    def diverges(*args, **kwargs):
        raise SimulationError("step size underflow at t = 0.1 s")

    monkeypatch.setattr(fit, "simulate", diverges)
    outcomes, notes = fit_diagnosis(d, [disp], {"rotorcm.sim_params": p.as_flat_dict()})
    (o,) = outcomes
    assert notes == []
    assert o.size is None and o.weight == 1.0  # no evidence either way for the ranking
    assert o.reason.startswith("fit failed") and "eccentricity_m" in o.reason
    assert "step size underflow" in o.reason  # the simulator's own words
    assert o.as_dict()["fit_skipped"] == o.reason


@pytest.mark.slow
def test_fixed_seed_size_benchmark_guards_against_regressions(monkeypatch):
    """Twelve faulty scenarios of bench/size_accuracy.py with a fixed seed (the benchmark
    itself draws a new one each run). Floors far below the fresh-seed figures of
    docs/fault_size.md (within 20 % 0.9+, coverage 0.9+), so that only a real regression
    fails a 12-scenario draw; no fit may raise."""
    import importlib.util

    from rotorcm.paths import repo_root

    path = repo_root() / "bench" / "size_accuracy.py"
    spec = importlib.util.spec_from_file_location("size_accuracy", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "size_accuracy", bench)  # dataclasses and pickling
    spec.loader.exec_module(bench)
    lines, fig = bench.evaluate(bench.faulty_scenarios(20261217, 12), workers=2,
                                sample_rate_hz=10000.0)
    assert not any("fit failed" in ln for ln in lines), lines
    assert fig["scored"] >= 3, lines
    assert fig["within"] >= 0.5 and fig["coverage"] >= 0.5, (fig, lines)


def test_size_benchmark_scores_every_scenario_a_deep_spall_by_its_width(monkeypatch):
    """bench/size_accuracy.py's figures count every scored size: a deep spall (its depth a
    one-sided bound) is scored by its width, not left out; its depth is printed apart."""
    import importlib.util
    from types import SimpleNamespace

    from rotorcm.paths import repo_root

    path = repo_root() / "bench" / "size_accuracy.py"
    spec = importlib.util.spec_from_file_location("size_accuracy", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "size_accuracy", bench)
    spec.loader.exec_module(bench)
    sc = SimpleNamespace(describe=lambda: "scenario", primary="outer_race_defect")

    def outcome(scored):
        r = bench.Result(scored=scored, fit_s=1.0)
        return SimpleNamespace(extra=r, error="", type_right=True, declinable=False, scenario=sc)

    deep = bench.Scored("outer_race_defect", "outer_spall_width_rad", 0.05, 0.052, 0.045,
                        0.06, 1.1, True, {}, (2e-5, 3e-6, 3e-6, 1e-3, False, True))
    off = bench.Scored("outer_race_defect", "outer_spall_width_rad", 0.05, 0.08, 0.07,
                       0.09, 1.1, False, {}, (2e-6, 2e-6, 1.8e-6, 2.2e-6, True, False))
    lines, fig = bench.summarize([outcome([deep]), outcome([off])])
    assert fig["scored"] == 2.0
    assert fig["within"] == 0.5 and fig["coverage"] == 0.5  # both counted, none excluded
    depth_line = next(ln for ln in lines if ln.startswith("spall depth"))
    assert "identified 1" in depth_line and "'depth ≥ x' 1" in depth_line


def test_outer_waviness_without_an_order_searches_the_orders_that_excite_its_lines():
    """No wave order from the analyzer: the orders q·Nb ± 1, q·Nb and q·Nb ± 2 of the VC
    harmonics q the fault raised are screened and the best fitted instead of skipping. A
    JIS 6306 (8 balls) with outer-race waviness of order 9 (= Nb + 1): the amplitude within
    20 % and the order found."""
    from rotorcm.apps.fit import outer_waviness_orders

    assert outer_waviness_orders(8, [1, 2]) == [7, 9, 8, 6, 10, 15, 17, 16, 14, 18]
    assert outer_waviness_orders(7, [4]) == [27, 29, 28, 26, 30]
    rpm, pmax = float(RNG.uniform(1500, 3000)), float(RNG.uniform(1e-6, 3e-6))
    _, d, blocks, custom = _fit_outer_waviness_without_order(rpm, pmax, 9)
    # the other waviness types still need the analyzer's order
    d2 = _as_hypothesis(d, FaultType.INNER_RACE_WAVINESS, None)
    (o2,), _ = fit_diagnosis(d2, blocks, custom)
    assert o2.size is None and o2.reason == "wave order not identified"
    # a secondary outer-race waviness without an order is not searched (the fit's time)
    d3 = dataclasses.replace(d, faults=[Hypothesis(FaultType.FLUID_FILM_WHIRL, 0.9, 0.5, "t"),
                                        Hypothesis(FaultType.OUTER_RACE_WAVINESS, 0.8, 0.5,
                                                   "t", None)])
    (_, o3), _ = fit_diagnosis(d3, blocks, custom)
    assert o3.size is None and "most confident hypothesis only" in o3.reason


def test_high_outer_waviness_order_is_read_from_the_raised_vc_harmonic():
    """An outer-race waviness of order 34 on a JIS 6306 (8 balls; 34 = 4·8 + 2, none of the
    linear-theory orders q·Nb ± 1 of q = 1, 2 the search tried before, which fitted such a
    race 3-7x too large at misfit 12-13): the 4th VC harmonic it raises names the candidate
    orders, the screening finds 34, and the amplitude is within 20 % (the benchmark's
    tolerance: the forward model is the simulator itself, but the measured levels are Welch
    averages of a longer record and the forward model's one segment after a short
    transient)."""
    rpm, pmax = float(RNG.uniform(1200, 2400)), float(RNG.uniform(0.3e-6, 1e-6))
    o, *_ = _fit_outer_waviness_without_order(rpm, pmax, 34)
    assert o.size.misfit < 2.0


def _fake_spall_record(calls, saturates_at_m):
    """A forward record whose one line grows with the spall depth up to ``saturates_at_m``
    and not beyond (the ball no longer reaches the bottom), and with the width."""
    from types import SimpleNamespace

    def record(setting, theta):
        depth, width = (float(v) for v in theta)
        calls.append((depth, width))
        t = np.arange(4096) / FS
        amp = 1e-3 * min(depth, saturates_at_m) / saturates_at_m * (1.0 + width)
        return SimpleNamespace(samples=np.atleast_2d(amp * np.sin(2 * np.pi * 500.0 * t)))

    return record


def _spall_setting(parameters=("outer_spall_depth_m", "outer_spall_width_rad")):
    from rotorcm.apps.fit import FitSetting

    return FitSetting(SimParams.from_preset("jis6306"), parameters, Quantity.ACCELERATION,
                      ("disc_x",), FS, 4096, 4096 / FS, 0.3, (500.0,))


def test_a_spall_deeper_than_the_ball_reaches_is_not_simulated_again(monkeypatch):
    """Two depths with bit-identical raw line levels: no ball touched the bottom, so every
    deeper spall of the same width is that response, taken without a run; another width,
    or levels that agree only at the floor, are simulated."""
    import rotorcm.apps.fit as fit

    calls: list[tuple[float, float]] = []
    monkeypatch.setattr(fit, "simulated_record", _fake_spall_record(calls, 8e-6))
    memo: dict = {}
    run = fit._forward(_spall_setting(), np.full(1, -400.0), memo)
    levels = {d: run([d, 0.05]) for d in (1e-6, 1e-5, 3e-5, 1e-4, 1e-3)}
    assert [d for d, _ in calls] == [1e-6, 1e-5, 3e-5]  # 1e-5 = 3e-5: saturated
    assert np.array_equal(levels[1e-4], levels[1e-5]) and levels[1e-6][0] < levels[1e-5][0]
    run([1e-4, 0.08])  # another width: simulated
    assert calls[-1] == (1e-4, 0.08)
    # equal only after the floor (both runs far below it): no saturation is inferred
    calls.clear()
    low = fit._forward(_spall_setting(), np.full(1, 0.0), {})
    first, second = low([1e-9, 0.05]), low([2e-9, 0.05])
    assert np.array_equal(first, second)
    low([1e-5, 0.05])
    assert [d for d, _ in calls] == [1e-9, 2e-9, 1e-5]
    # a size that is not a spall's depth is never taken from another run
    calls.clear()
    other = fit._forward(_spall_setting(("inner_waviness_pmax_m", "outer_spall_width_rad")),
                         np.full(1, -400.0), {})
    for d in (1e-5, 3e-5, 1e-4):
        other([d, 0.05])
    assert len(calls) == 3


def test_the_forward_model_integrates_at_the_fits_tolerances():
    """The fit's forward model runs with absolute tolerances of at least FORWARD_ATOL_* (the
    evidence levels move by < 0.05 dB, docs/fault_size.md "Speed"); a machine file's looser
    ones are kept, and nothing else of the machine changes."""
    from rotorcm.apps.fit import FORWARD_ATOL_M, FORWARD_ATOL_M_PER_S, forward_machine

    p = SimParams.from_preset("jis6306", eccentricity_m=2e-5)
    f = forward_machine(p)
    assert (f.integrator.atol_m, f.integrator.atol_m_per_s) == (FORWARD_ATOL_M,
                                                                 FORWARD_ATOL_M_PER_S)
    assert f.integrator.rtol == p.integrator.rtol and f.unbalance == p.unbalance
    loose = forward_machine(p.with_updates(atol_m=1e-9))
    assert loose.integrator.atol_m == 1e-9


def test_inner_waviness_orders_name_the_order_of_a_raised_line():
    """``|q f_vc − n N f_s|``: the line 22X − 3VC of a 4770 rpm JIS 6306 names order 22 (and
    11, whose second harmonic n = 2 lies there), not the torus line's order 5."""
    fs = 4770.0 / 60.0
    vc = load_preset("jis6306").frequencies(fs).vc_hz
    raised = abs(3 * vc - 22 * fs)
    named = inner_waviness_orders([raised], fs, vc, tol_hz=1.5)
    assert 22 in named and 11 in named and 5 not in named
    assert inner_waviness_orders([5 * fs - vc], fs, vc, tol_hz=1.5)[0] == 5
    assert inner_waviness_orders([0.37 * fs], fs, vc, tol_hz=0.1) == []  # no order there


def test_raised_lines_are_the_faults_lines_not_the_strongest_ones():
    """A strong line present in the healthy twin too is not raised; a weaker new line is."""
    t = np.arange(40_000) / FS
    rng = np.random.default_rng(5)
    healthy = np.atleast_2d(1e-5 * np.sin(2 * np.pi * 152.3 * t)
                            + 1e-9 * rng.standard_normal(t.size))
    measured = healthy + 1e-7 * np.sin(2 * np.pi * 1013.2 * t)
    top = raised_lines(measured, healthy, FS, 8192)
    assert top and top[0][0] == pytest.approx(1013.2, abs=2 * FS / 8192)
    assert all(abs(f - 152.3) > 5.0 for f, _ in top)
    assert top[0][1] > 30.0  # 1e-7 over a 1e-9 floor
    with pytest.raises(ParameterError, match="healthy"):
        raised_lines(measured, np.vstack([healthy, healthy]), FS, 8192)


def test_an_inner_waviness_order_the_analyzer_misnamed_is_read_from_the_raised_lines():
    """The size benchmark's case (seed 352268708, #0): order-22 inner-race waviness of
    0.25 µm at 4770 rpm beside a 7.5 µm unbalance, which the analyzer called order 5 (the
    healthy machine's torus line 5X − VC is the record's strongest). Fitted as order 5 the
    size went to the 10 nm bound at misfit 1.3 (order 5's lines are not raised, so no size
    of order 5 is wrong there); the line raised most over the healthy twin, 22X − 3VC,
    names order 22, which screens better on the common lines and is fitted. Tolerance 20 %
    (the benchmark's), the truth inside the 90 % interval."""
    pmax = 2.45e-7
    p = SimParams.from_preset("jis6306", shaft_speed_hz=4770.0 / 60, inner_waviness_pmax_m=pmax,
                              inner_waviness_order=22, inner_waviness_phase_rad=2.23,
                              eccentricity_m=7.5e-6)
    d, blocks, custom = _diagnose(p)
    d = _as_hypothesis(d, FaultType.INNER_RACE_WAVINESS, 5)
    (o,), notes = fit_diagnosis(d, blocks, custom)
    assert notes == [] and o.size is not None, o.reason
    assert o.order == 22, (o.order, o.size)
    assert o.size.value == pytest.approx(pmax, rel=0.2), o.size
    assert o.size.low <= pmax <= o.size.high, o.size


def test_the_fit_segment_spans_75_turns_at_speed_at_most_1_7_s_and_34_turns_below():
    """segment_samples: a power of two of ≥ 75 turns and ≥ 1 s where that fits in
    SEGMENT_MAX_S; below, the cap, but never fewer than SEGMENT_MIN_TURNS turns (lines closer
    than the resolution merge unlike in the measured and the forward record); at most half
    the record."""
    from rotorcm.apps.fit import (
        SEGMENT_MAX_S,
        SEGMENT_MIN_TURNS,
        SEGMENT_QUANTUM,
        segment_samples,
    )
    rate, long = 20_000.0, 10**7
    for rpm in (640.0, 700.0, 887.0, 1000.0, 1800.0, 2650.0, 3000.0, 6000.0):
        shaft_hz = rpm / 60.0
        seg = segment_samples(rate, shaft_hz, long)
        turns = seg / rate * shaft_hz
        assert turns >= SEGMENT_MIN_TURNS
        if turns >= SEGMENT_MIN_TURNS + SEGMENT_QUANTUM / rate * shaft_hz:  # not lengthened
            assert seg & (seg - 1) == 0
            want_s = min(max(1.0, 75.0 / shaft_hz), SEGMENT_MAX_S)
            assert want_s / 2 < seg / rate <= want_s
    assert segment_samples(rate, 887.0 / 60.0, long) / rate < 2.4  # was 2**16 samples, 3.3 s
    assert segment_samples(rate, 10.0, 40_000) <= 20_000  # half the record at most
    assert segment_samples(rate, 10.0, 300) == 256
    for shaft_hz in (10.0, 14.8, 50.0):  # the calibration's: the turn-based power of two alone
        old = 1 << int(math.floor(math.log2(min(max(1.0, 75.0 / shaft_hz) * rate, long / 2))))
        assert segment_samples(rate, shaft_hz, long, max_s=math.inf) == old
        assert segment_samples(rate, shaft_hz, long) <= old  # the cap only shortens
    # a short record (live 3.2 s windows at 5 kHz, 1000 rpm): the turn-based 4096 stays
    assert segment_samples(5000.0, 1000.0 / 60.0, 16_000) == 4096
