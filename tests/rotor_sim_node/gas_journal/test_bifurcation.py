"""Stability thresholds of the gas journal rotor (docs/model.md §6.8, §8 checks 26–27), coarse
sweep.

The seed reports the loss of periodic motion at m_s ≈ 0.19 kg (flat bore) and ≈ 0.75 kg with
circumferential waviness N = 5, A = 1 µm; axial waviness barely moves it. Here the onset is
the sign change of the growth rate of the free motion about the static equilibrium (the
half-frequency whirl), on a coarse 40×8 grid with 40 revolutions per point (the full sweep on
the default grid is a documented command in docs/gas_bearing.md). Asserted: the ordering
(wavy threshold ≫ flat threshold; axial ≈ flat) and the 0.5X whirl, not the numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.gas_journal.bifurcation import (
    Motion,
    SweepPoint,
    classify_section,
    periodicity_threshold,
    poincare_run,
    sweep,
    whirl_growth_rate,
)
from rotor_sim_node.gas_journal.params import GasJournalParams

COARSE = GasJournalParams(n_theta=40, n_eta=8)
WAVY = {"circ_wave_number": 5, "circ_wave_amplitude_m": 1e-6}


def growth(mass_kg: float, **kw: object) -> tuple[float, float]:
    return whirl_growth_rate(COARSE.with_updates(half_rotor_mass_kg=mass_kg, **kw), revs=40)


def test_flat_bore_loses_stability_between_light_and_heavy_rotor():
    """Flat bore: 0.12 kg decays, 0.35 kg grows, both at the half-frequency whirl."""
    s_light, r_light = growth(0.12)
    s_heavy, r_heavy = growth(0.35)
    assert s_light < 0 < s_heavy
    assert r_light == pytest.approx(0.5, abs=0.05)
    assert r_heavy == pytest.approx(0.5, abs=0.05)


def test_circumferential_waviness_stabilises_axial_does_not():
    """At 0.35 kg: N = 5, A = 1 µm decays (threshold ≫ flat); axial A = 1 µm still grows;
    the wavy bore loses stability only at a much heavier rotor (1.5 kg grows)."""
    assert growth(0.35, **WAVY)[0] < 0
    assert growth(0.35, axial_wave_amplitude_m=1e-6)[0] > 0
    assert growth(1.5, **WAVY)[0] > 0


def test_threshold_ordering_on_a_coarse_mass_sweep():
    """First unstable mass on a coarse list: wavy ≥ 3× flat (seed: 0.75 vs 0.19 kg)."""
    masses = [0.15, 0.25, 0.4, 0.6, 0.9, 1.3]

    def first_unstable(**kw: object) -> float:
        for m in masses:
            if growth(m, **kw)[0] > 0:
                return m
        return float("inf")

    flat = first_unstable()
    wavy = first_unstable(**WAVY)
    assert flat <= 0.25
    assert wavy >= 3 * flat


def test_classifier_on_synthetic_sections():
    """Period-1, period-3 and quasi-periodic sections are told apart."""
    n = np.arange(64)
    fixed = np.tile([0.01, 0.02], (64, 1)) + 1e-6 * np.sin(n)[:, None]
    assert classify_section(fixed)[:2] == (Motion.PERIODIC, 1)
    three = np.stack([np.cos(2 * np.pi * n / 3), np.sin(2 * np.pi * n / 3)], axis=1) * 0.05
    assert classify_section(three)[:2] == (Motion.SUBHARMONIC, 3)
    golden = 2 * np.pi * n * (np.sqrt(5) - 1) / 2
    ring = 0.05 * np.stack([np.cos(golden), np.sin(golden)], axis=1)
    assert classify_section(ring)[0] is Motion.IRREGULAR


def test_unstable_rotor_is_not_periodic_and_sweep_reports_threshold():
    """A heavy flat-bore rotor (0.6 kg) whirls: its Poincaré section is not period-1 (or it
    rubs); :func:`periodicity_threshold` returns the first such value of a sweep."""
    pts = sweep(COARSE, "half_rotor_mass_kg", [0.6], transient_revs=120, kept_revs=16)
    assert pts[0].motion is not Motion.PERIODIC
    assert pts[0].value == 0.6
    fake = [SweepPoint(0.1, Motion.PERIODIC, 1, 0.0, np.empty((0, 8)), 0.9),
            pts[0]]
    assert periodicity_threshold(fake) == 0.6
    assert np.isnan(periodicity_threshold(fake[:1]))


def test_poincare_run_reports_rub_as_motion_not_exception():
    """A rub during the run becomes Motion.RUB with the message (no exception, no NaN)."""
    p = COARSE.with_updates(half_rotor_mass_kg=0.05, scheme="seed_taylor")
    pt = poincare_run(p, transient_revs=40, kept_revs=16)
    assert pt.motion is Motion.RUB
    assert "rub at t" in pt.message
