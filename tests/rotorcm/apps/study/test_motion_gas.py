"""rotorcm.apps.study.motion_gas: gas journal motion scenarios, whirl line, a run's truth."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rotorcm.apps.study.motion_gas import (
    GasScenario,
    draw_gas_scenarios,
    run_gas_scenario,
    whirl_frequency,
)


def test_draws_are_reproducible_and_span_the_envelope():
    a = draw_gas_scenarios(4, 200)
    assert a == draw_gas_scenarios(4, 200) and a != draw_gas_scenarios(5, 200)
    mass = np.array([s.mass_kg for s in a])
    assert mass.min() >= 0.12 and mass.max() <= 1.2 and mass.min() < 0.15 and mass.max() > 1.0
    assert all(1000.0 <= s.speed_rad_s <= 2000.0 for s in a)
    assert {s.wave_number for s in a} == {0, 5}
    assert all((s.wave_number == 0) == (s.wave_amplitude_m == 0.0) for s in a)
    assert "flat bore" in a[0].describe() or "bore N = 5" in a[0].describe()
    assert a[0].params().half_rotor_mass_kg == a[0].mass_kg


def test_whirl_frequency_is_the_strongest_line_off_the_harmonics():
    fs, f_s = 4000.0, 100.0
    t = np.arange(int(4 * fs)) / fs
    x = np.cos(2 * np.pi * f_s * t) + 0.2 * np.cos(2 * np.pi * 3 * f_s * t) \
        + 0.05 * np.cos(2 * np.pi * 0.47 * f_s * t)
    assert whirl_frequency(np.vstack([x, x]), fs, f_s) == pytest.approx(47.0, abs=0.5)
    assert whirl_frequency(np.cos(2 * np.pi * f_s * t), fs, f_s) is None


@pytest.mark.slow
def test_light_rotor_is_period_1_and_a_failure_is_recorded():
    """A light flat-bore rotor (0.12 kg, below the seed's 0.19 kg) runs synchronously: the
    truth is period-1 and the analyzer, in the fluid-film mode, agrees."""
    sc = GasScenario(0, 1500.0, 0.12, 0.15e-6, 0, 0.0, 0.01, 3)
    out = run_gas_scenario(sc, n_windows=1, ref_turns=100, window_s=1.0)
    assert out.error == "" and out.truth is not None
    assert out.truth.label == "period-1", out.truth.reason
    assert out.calls == ["period-1"]
    bad = run_gas_scenario(dataclasses.replace(sc, mass_kg=-1.0), n_windows=1)
    assert bad.error and bad.truth is None
