"""Identification on the real ball-bearing simulator vs its numerical linearization.

The symmetric 4-DOF rotor (docs/model.md §2.2, JIS 6306, e = 0) is shaken at both journals by a
5 N stepped sine at 400/600/800/1000 Hz (around the journal-on-balls modes, well above the
198.6 Hz disc mode, docs/model.md §2.4) in x and y. The reference is the VC-averaged linearization
condensed on the journal (:func:`rotor_sim_node.linearize.reference_coefficients`). The
issue asks for the identified direct stiffness within 10 %; the residual difference comes
from the contact nonlinearity and the varying compliance (the horizontal stiffness of the
bearing is modulated by ±35 % over a ball pass at γ0 = 5 μm).
"""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.identification import IdentificationConfig, identify_records
from fault_analyzer_node.identification_segments import records_from_steps
from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.excitation import SteppedSine, run_stepped_sine
from rotor_sim_node.linearize import reference_coefficients
from rotor_sim_node.params import SimParams

FREQS = (400.0, 600.0, 800.0, 1000.0)


def _identify(**updates):
    prm = SimParams.from_preset("jis6306", eccentricity_m=0.0, symmetric=True, **updates)
    rotor = BallBearingRotor(prm, sample_rate_hz=20_000.0)
    rotor.advance(2000)  # 0.1 s run-in from the static equilibrium
    sched = SteppedSine(FREQS, amplitude_n=5.0, settle_s=0.03, record_cycles=40,
                        start_s=rotor.time_s)
    run = run_stepped_sine(rotor, sched)
    resp = np.vstack([run.channel("journal_l_x"), run.channel("journal_l_y")])
    recs = records_from_steps(run.times_s, run.force_n, resp,
                              [s.as_dict() for s in sched.steps])
    res = identify_records(recs, IdentificationConfig(mass_kg=prm.rotor.journal_mass_kg))
    ref = reference_coefficients(prm, FREQS)
    return res, ref


@pytest.fixture(scope="module")
def gap_5um():
    return _identify(radial_gap_m=5e-6)


def test_direct_stiffness_within_10_percent_of_linearization(gap_5um):
    """Kxx and Kyy identified from the simulated test within 10 % of the linearization."""
    res, ref = gap_5um
    k, k_ref = np.diag(res.stiffness_n_per_m), np.diag(ref.stiffness_n_per_m)
    assert np.all(np.abs(k / k_ref - 1) < 0.10), (k, k_ref)
    # the bearing part alone (identified minus the known rest of the linear model)
    kb_id = k - (k_ref - np.diag(ref.bearing_stiffness_n_per_m))
    assert np.all(np.abs(kb_id / np.diag(ref.bearing_stiffness_n_per_m) - 1) < 0.10)
    assert res.modal.stable
    assert res.condition_number < 10.0


def test_identified_stiffness_falls_with_clearance_and_rises_with_load(gap_5um):
    """Trend from identification (not only linearization): Kyy(γ0 = 1 μm) > Kyy(5 μm) >
    Kyy(10 μm) at the rotor's weight, and Kyy rises when the load doubles (2 g)."""
    k5 = gap_5um[0].stiffness_n_per_m[1, 1]
    res1, ref1 = _identify(radial_gap_m=1e-6)
    res10, ref10 = _identify(radial_gap_m=10e-6)
    res_load, ref_load = _identify(radial_gap_m=5e-6, gravity_m_per_s2=2 * 9.81)
    k1, k10, kl = (r.stiffness_n_per_m[1, 1] for r in (res1, res10, res_load))
    assert k1 > k5 > k10
    assert kl > k5
    for res, ref in ((res1, ref1), (res10, ref10), (res_load, ref_load)):
        assert res.stiffness_n_per_m[1, 1] == pytest.approx(ref.stiffness_n_per_m[1, 1],
                                                            rel=0.10)


def test_six_dof_left_journal_excitation():
    """6-DOF rotor, force on the left journal only: Kxx, Kyy within 10 % of the condensed
    linearization for that journal (the right journal and the disc move along)."""
    from fault_analyzer_node.identification_segments import identify_time_series

    prm = SimParams.from_preset("jis6306", eccentricity_m=0.0, radial_gap_m=5e-6)
    rotor = BallBearingRotor(prm, sample_rate_hz=20_000.0)
    rotor.advance(2000)
    sched = SteppedSine(FREQS, amplitude_n=5.0, settle_s=0.03, record_cycles=40,
                        start_s=rotor.time_s, target="journal_left")
    run = run_stepped_sine(rotor, sched)
    resp = np.vstack([run.channel("journal_l_x"), run.channel("journal_l_y")])
    res, _ = identify_time_series(run.times_s, run.force_n, resp, mass_kg=4.0,
                                  steps=[s.as_dict() for s in sched.steps])
    ref = reference_coefficients(prm, FREQS, journal="left")
    ratio = np.diag(res.stiffness_n_per_m) / np.diag(ref.stiffness_n_per_m)
    assert np.all(np.abs(ratio - 1) < 0.10), ratio
