"""Gas-film whirl recognised on the gas journal bearing model (issue 8, docs/model.md §6.8).

Coarse grid (36 x 8, 100 steps per turn) to keep the test short; on it the smooth-bore
rotor is stable at 0.12 kg and whirls at half speed at 0.4 kg.
"""

from __future__ import annotations

import pytest

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.classify import ClassifierThresholds, LabelledPeak, classify_fluid_film
from fault_analyzer_node.families import kinematic_lines
from rotor_sim_node.models import create_model, to_records
from rotorcm.bearings import load_preset

GRID = {"n_theta": 36, "n_eta": 8, "steps_per_revolution": 100}
#: the shaft lines of the fluid-film labelling (what the rules read: family, harmonic)
_LINES = {ln.label: ln for ln in kinematic_lines(100.0, load_preset("jis6306"),
                                                 fmax_hz=1000.0)}


def _lp(freq_hz, amplitude, snr, label):
    """A peak as the analyzer labels it: with the kinematic line of its label."""
    return LabelledPeak(freq_hz, amplitude, snr, label, _LINES[label])


def _diagnose(mass_kg: float):
    model = create_model("gas_journal", preset="", sample_rate_hz=0,
                         overrides={"half_rotor_mass_kg": mass_kg, **GRID})
    model.advance(300 * 100)
    disp, _, shaft = to_records(model.advance(100 * 100), start_ns=0, frame_id="gas")
    return analyze(disp, bearing=load_preset("jis6306"), shaft=shaft,
                   config=AnalyzerConfig(window_s=disp.duration_s / 2, fluid_film=True))


@pytest.fixture(scope="module")
def light_and_heavy():
    return _diagnose(0.12), _diagnose(0.4)


def test_whirl_reported_above_threshold_only(light_and_heavy):
    """0.12 kg: unbalance only; 0.4 kg: fluid_film_whirl first, with a 0.5X line."""
    light, heavy = light_and_heavy
    assert [h.type.value for h in light.faults] == ["unbalance"]
    assert heavy.faults[0].type.value == "fluid_film_whirl"
    assert "0.49" in heavy.faults[0].evidence or "0.50" in heavy.faults[0].evidence
    assert not any(p["label"] in ("VC", "BPFO", "BPFI") for p in heavy.peaks)


def test_whirl_severity_grows_with_mass():
    """The whirl level relative to 1X grows with the half rotor mass past the threshold."""
    th = ClassifierThresholds()
    base = [_lp(100.0, 1e-6, 1e6, "1X")]
    sev = [classify_fluid_film([*base, _lp(49.7, a, 1e6, "X/2")], shaft_hz=100.0,
                               th=th)[-1].severity for a in (1e-8, 1e-7, 1e-6)]
    assert sev == sorted(sev) and sev[-1] == 1.0


def test_no_whirl_line_no_whirl_hypothesis():
    """A clean 1X spectrum gives only unbalance."""
    hyps = classify_fluid_film([_lp(100.0, 1e-6, 1e6, "1X")], shaft_hz=100.0,
                               th=ClassifierThresholds())
    assert [h.type.value for h in hyps] == ["unbalance"]
