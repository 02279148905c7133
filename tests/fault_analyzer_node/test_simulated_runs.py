"""Simulated runs (rotor_sim_node ball-bearing model, JIS 6306) at two speeds.

Each injected fault must be the top hypothesis; the healthy run must have no fault above the
report confidence 0.2 (docs/classification.md). Distributed faults are diagnosed from the
displacement record; localized spalls from displacement + acceleration (the acceleration with
a sensor noise floor of 5 % of its RMS, seeded: the simulator's acceleration is noise free).
Every faulty run is given the healthy run at its speed as the VC baseline (``VcBaseline``):
outer-race waviness creates no new lines (docs/model.md §4.2) and is judged from the VC harmonics of
every channel against it, and the other faults must still come first. The journal channels
are given to the analyzer (``journal_channels``): the simulator's journal displacement is
measured from the housing centre, so excessive clearance is judged from the journal
excursion against the nominal gap. A confusion table is printed.
"""

from __future__ import annotations

import numpy as np
import pytest

sim = pytest.importorskip("rotor_sim_node.ball_rotor")
from fault_analyzer_node.analysis import AnalyzerConfig, analyze  # noqa: E402
from fault_analyzer_node.classify import FaultType  # noqa: E402
from fault_analyzer_node.vc_baseline import VcBaseline  # noqa: E402
from rotor_sim_node.chunk import chunk_to_records  # noqa: E402
from rotor_sim_node.params import SimParams  # noqa: E402
from rotorcm.bearings import load_preset  # noqa: E402
from rotorcm.signals import Quantity, VibrationBlock  # noqa: E402

JIS = load_preset("jis6306")
SPEEDS_RPM = (1500.0, 3000.0)
#: the journal probes measure from the housing centre (DC-coupled): clearance is measured
JOURNAL_CHANNELS = ("journal_l_x", "journal_l_y", "journal_r_x", "journal_r_y")
N_REV = 120
FS = 10_000.0
#: case -> (simulator updates, expected top type or None for healthy, uses acceleration)
CASES = {
    "healthy": ({"eccentricity_m": 0.0}, None, False),
    "unbalance": ({"eccentricity_m": 5e-5}, "unbalance", False),
    "excessive_clearance": ({"eccentricity_m": 5e-5, "radial_gap_m": 40e-6},
                            "excessive_clearance", False),
    "inner_race_waviness": ({"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6,
                             "inner_waviness_order": 9}, "inner_race_waviness", False),
    "outer_race_waviness": ({"eccentricity_m": 0.0, "outer_waviness_pmax_m": 1e-6,
                             "outer_waviness_order": 7}, "outer_race_waviness", False),
    "ball_waviness": ({"eccentricity_m": 0.0, "ball_waviness_pmax_m": 1e-6,
                       "ball_waviness_order": 2}, "ball_waviness", False),
    "outer_race_defect": ({"eccentricity_m": 0.0, "outer_spall_depth_m": 5e-6},
                          "outer_race_defect", True),
    "inner_race_defect": ({"eccentricity_m": 0.0, "inner_spall_depth_m": 5e-6},
                          "inner_race_defect", True),
    "ball_defect": ({"eccentricity_m": 0.0, "ball_spall_depth_m": 5e-6}, "ball_defect", True),
}
_CACHE: dict[tuple[str, float], object] = {}


def _simulate(case: str, rpm: float):
    """(records, shaft reference) of a simulated run of ``N_REV`` turns after 1 s."""
    updates, _, with_acc = CASES[case]
    params = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60.0, **updates)
    chunk = sim.simulate(params, N_REV / (rpm / 60.0), FS, discard_s=1.0,
                         with_acceleration=with_acc)
    disp, _vel, shaft = chunk_to_records(chunk)
    blocks = [disp]
    if with_acc:
        a = chunk.acceleration
        noise = 0.05 * a.std(axis=1, keepdims=True) * np.random.default_rng(1).standard_normal(
            a.shape)
        blocks.append(VibrationBlock(stamp_ns=disp.stamp_ns, frame_id=disp.frame_id,
                                     quantity=Quantity.ACCELERATION, unit="m/s^2",
                                     sample_rate_hz=FS, first_sample_index=disp.first_sample_index,
                                     channel_names=disp.channel_names, samples=a + noise))
    return blocks, shaft


def _config(rpm: float) -> AnalyzerConfig:
    return AnalyzerConfig(window_s=N_REV / (rpm / 60.0) / 2, journal_channels=JOURNAL_CHANNELS)


def _run(case: str, rpm: float):
    """Diagnosis of a case; every faulty case is given the healthy run at its speed as the
    VC baseline, as a monitoring user would (outer-race waviness needs it)."""
    key = (case, rpm)
    if key not in _CACHE:
        blocks, shaft = _simulate(case, rpm)
        baseline = VcBaseline.from_diagnosis(_run("healthy", rpm)) if case != "healthy" else None
        _CACHE[key] = analyze(blocks, bearing=JIS, shaft=shaft, config=_config(rpm),
                              baseline=baseline)
    return _CACHE[key]


@pytest.mark.parametrize(("case", "rpm"), [pytest.param(c, r, id=f"{c}-{r:.0f}rpm")
                                           for c in CASES for r in SPEEDS_RPM])
def test_injected_fault_is_top_hypothesis(case, rpm):
    d = _run(case, rpm)
    want = CASES[case][1]
    if want is None:
        assert d.faults == [], [(h.type.value, round(h.confidence, 2)) for h in d.faults]
    else:
        assert d.faults, "no fault reported"
        assert d.faults[0].type.value == want, [(h.type.value, round(h.confidence, 2))
                                                 for h in d.faults[:3]]


def test_print_simulated_confusion_table(capsys):
    lines = ["", "Simulated runs (JIS 6306, 120 rev): injected -> top hypothesis (confidence)"]
    lines.append(f"{'injected':22s}" + "".join(f"{r:>34.0f} rpm" for r in SPEEDS_RPM))
    for case in CASES:
        cells = []
        for rpm in SPEEDS_RPM:
            d = _run(case, rpm)
            top = d.faults[0] if d.faults else None
            cells.append(f"{top.type.value} {top.confidence:.2f}" if top else "healthy")
        lines.append(f"{case:22s}" + "".join(f"{c:>38s}" for c in cells))
    with capsys.disabled():
        print("\n".join(lines))
    assert all((c, r) in _CACHE for c in CASES for r in SPEEDS_RPM)


@pytest.mark.parametrize("rpm", SPEEDS_RPM)
def test_healthy_against_a_baseline_one_percent_off_speed_is_quiet(rpm):
    """Within the baseline speed tolerance (1 %) the VC harmonics of a healthy rotor move by
    less than the 6 dB alarm (they follow the resonances): no outer-race waviness."""
    near = rpm * (1 + AnalyzerConfig().baseline_speed_tol)
    base = VcBaseline.from_diagnosis(_run("healthy", near))
    blocks, shaft = _simulate("healthy", rpm)
    d = analyze(blocks, bearing=JIS, shaft=shaft, config=_config(rpm), baseline=base)
    assert d.faults == [], [(h.type.value, round(h.confidence, 2)) for h in d.faults]
    assert d.notes == []


@pytest.mark.parametrize(("updates", "inner_order"), [
    ({"eccentricity_m": 5e-5}, None),
    ({"eccentricity_m": 2e-5, "inner_waviness_pmax_m": 1e-6, "inner_waviness_order": 9}, 9),
], ids=["unbalance", "unbalance+inner_waviness_9"])
def test_unbalance_torus_is_not_inner_race_waviness(updates, inner_order):
    """1000 rpm (the demo's speed): the unbalance torus |q·f_vc ± m·f_s| fills order m = 4,
    which was reported as inner-race waviness N = 4 at 0.86; a real N = 9 waviness beside
    the unbalance stands out of its neighbouring orders and stays."""
    rpm = 1000.0
    params = SimParams.from_preset("jis6306", shaft_speed_hz=rpm / 60.0, **updates)
    chunk = sim.simulate(params, N_REV / (rpm / 60.0), FS, discard_s=1.0)
    disp, _vel, shaft = chunk_to_records(chunk)
    d = analyze(disp, bearing=JIS, shaft=shaft, config=_config(rpm))
    assert d.faults and FaultType.UNBALANCE in {h.type for h in d.faults}
    inner = [h for h in d.faults if h.type is FaultType.INNER_RACE_WAVINESS]
    if inner_order is None:
        assert inner == [], inner[0].evidence
    else:
        assert inner and inner[0].wave_order == inner_order and inner[0].rule_score > 0.9


def test_loose_bearing_without_references_is_found_from_the_journals_vc_modulation():
    """h5 (issue 15): a JIS 6306 bearing of nominal gap 11.8 µm run at 2 × that gap, 930 rpm,
    a residual unbalance of 5 µm, displacement only, no baseline and no journal position
    (probes not zeroed at the housing centre): 1X does not dominate VC, but the journals'
    VC harmonics exceed what any gap up to 1.5 × nominal makes under the rotor's weight share
    (the quasi-static contact law), so it is excessive clearance; the nominal machine is
    not."""
    from fault_analyzer_node.unbalance import RotorModel
    from rotorcm.bearings import load_preset_table

    rotor = RotorModel.from_mapping(load_preset_table("jis6306")["rotor"])
    cfg = AnalyzerConfig(window_s=2.0, rotor=rotor)
    nominal = load_preset("jis6306", radial_gap_m=11.8e-6)
    calls = {}
    for name, gap in (("loose", 23.8e-6), ("nominal", 11.8e-6)):
        params = SimParams.from_preset("jis6306", shaft_speed_hz=15.5, radial_gap_m=gap,
                                       eccentricity_m=5e-6)
        chunk = sim.simulate(params, 4.0, 5000.0, discard_s=1.0)
        disp, _, shaft = chunk_to_records(chunk, start_ns=0)
        d = analyze(disp, bearing=nominal, shaft=shaft, config=cfg)
        calls[name] = {h.type: h for h in d.faults}
    loose = calls["loose"].get(FaultType.EXCESSIVE_CLEARANCE)
    assert loose is not None and loose.confidence >= 0.5, calls["loose"]
    assert "quasi-static contact law" in loose.evidence
    assert FaultType.EXCESSIVE_CLEARANCE not in calls["nominal"], calls["nominal"]
