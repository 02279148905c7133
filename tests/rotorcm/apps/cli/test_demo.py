"""rotorcm.apps.cli.demo: the fault size the demo prints after a phase's confirmation (from
a ``~/fit`` answer), the machine model made of its own simulator, and a fit that fails or
never answers as a note (the live demo itself runs a minute: ``make demo``; its refusal to
replace a user's folder is tested in test__output.py)."""

from __future__ import annotations

import math
from concurrent.futures import Future

import pytest
from rotorcm_msgs.msg import FaultHypothesis
from rotorcm_msgs.srv import FitFaults

from rotorcm.apps.analyzer_main import load_machine
from rotorcm.apps.cli.demo import PHASES, _Fit, fit_lines, machine_params, write_demo_machine

SHAFT_HZ = 1000.0 / 60.0


def _answer(*hyps: FaultHypothesis, success: bool = True, message: str = "") -> object:
    r = FitFaults.Response()
    r.success, r.message, r.hypotheses = success, message, list(hyps)
    return r


def test_waviness_size_is_shown_in_micrometres_beside_the_injected_one():
    h = FaultHypothesis(fault_type="inner_race_waviness", confidence=1.0,
                        size_parameter="inner_waviness_pmax_m", size_unit="m",
                        size_value=0.994e-6, size_low=0.99e-6, size_high=0.998e-6, misfit=1.17)
    assert fit_lines(_answer(h), PHASES[0], SHAFT_HZ) == [
        "estimated inner_waviness_pmax 0.994 [0.99, 0.998] µm, misfit 1.17 (injected 1 µm)"]


def test_unbalance_gets_its_iso_21940_grade_at_the_demo_speed():
    """e = 49.9 µm at 1000 rpm: e·Ω = 49.9e-6 m x 104.7 rad/s = 5.23 mm/s, i.e. G 6.3."""
    h = FaultHypothesis(fault_type="unbalance", confidence=0.99, size_parameter="eccentricity_m",
                        size_unit="m", size_value=49.9e-6, size_low=47.2e-6, size_high=52.8e-6,
                        misfit=0.01)
    assert fit_lines(_answer(h), PHASES[1], SHAFT_HZ) == [
        "estimated eccentricity 49.9 [47.2, 52.8] µm, misfit 0.01 (injected 50 µm)",
        "balance quality (ISO 21940-11) G 6.3 at 1000 rpm (e·Ω = 5.23 mm/s)"]


def test_no_size_is_a_note():
    assert fit_lines(_answer(success=False, message="no analysed window yet"), PHASES[0],
                     SHAFT_HZ) == ["note: fault size not estimated (no analysed window yet)"]
    unsized = FaultHypothesis(fault_type="unbalance", confidence=0.9, size_value=math.nan,
                              size_note="no record of a quantity this fit uses")
    assert fit_lines(_answer(unsized), PHASES[1], SHAFT_HZ) == [
        "note: unbalance not sized (no record of a quantity this fit uses)"]
    assert fit_lines(_answer(), PHASES[1], SHAFT_HZ) == ["note: nothing fitted"]


class _Client:
    def __init__(self, ready=True, future=None, error=None):
        self.ready, self.future, self.error = ready, future, error

    def service_is_ready(self):
        return self.ready

    def call_async(self, request):
        assert request.max_hypotheses == 1
        if self.error is not None:
            raise self.error
        return self.future


def test_a_failed_or_missing_fit_is_a_note_never_an_exception():
    absent = _Fit(_Client(ready=False))
    absent.ask()
    assert absent.lines == ["note: fault size not estimated (the analyzer's ~/fit service "
                            "is not available)"]
    broken = _Fit(_Client(error=RuntimeError("context invalid")))
    broken.ask()
    assert broken.lines == ["note: fault size not estimated (RuntimeError: context invalid)"]
    fut: Future = Future()
    failing = _Fit(_Client(future=fut))
    failing.ask()
    assert failing.poll(PHASES[0], SHAFT_HZ) is None  # not answered yet
    fut.set_exception(TimeoutError("gone"))
    assert failing.poll(PHASES[0], SHAFT_HZ) == [
        "note: fault size not estimated (TimeoutError: gone)"]
    assert failing.poll(PHASES[0], SHAFT_HZ) is None  # printed once
    slow = _Fit(_Client(future=Future()))
    slow.ask()
    assert slow.give_up()[0].startswith("note: fault size not estimated (the fit asked ")
    assert _Fit(_Client()).give_up() == [
        "note: fault size not estimated (the diagnosis was not confirmed)"]


def test_machine_model_is_the_demo_simulator_without_faults(tmp_path):
    m = machine_params(SHAFT_HZ)
    assert m.get_param("shaft_speed_hz") == pytest.approx(SHAFT_HZ)
    assert m.get_param("inner_waviness_pmax_m") == 0.0  # the fault size is what is fitted
    assert m.get_param("eccentricity_m") == 0.0  # the demo's balanced rotor (preset: 50 µm)
    back = load_machine(str(write_demo_machine(tmp_path / "machine.toml", SHAFT_HZ)))
    assert back.params.as_flat_dict() == m.as_flat_dict() and back.channels == {}
