"""fault_analyzer_node.clearance: the journal's Hertz deflection and the bearing load."""

from __future__ import annotations

import pytest

from fault_analyzer_node.clearance import bearing_load_n, hertz_deflection_m
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError

JIS = load_preset("jis6306")


@pytest.mark.parametrize(("gap_m", "sag_m"), [(0.0, 4.00e-6), (10e-6, 15.60e-6),
                                              (20e-6, 26.01e-6)])
def test_sag_of_the_default_rotor_matches_the_model_manual(gap_m, sag_m):
    """docs/model.md §2.4: journal sag under W = 196.7 N with a ball at the bottom."""
    w = bearing_load_n(disc_mass_kg=32.1, journal_mass_kg=4.0, gravity_m_per_s2=9.81,
                       eccentricity_m=0.0, shaft_hz=25.0)
    assert w == pytest.approx(196.7, abs=0.1)
    assert gap_m + hertz_deflection_m(w, gap_m, JIS) == pytest.approx(sag_m, abs=0.02e-6)


def test_deflection_grows_as_load_to_the_two_thirds_for_one_ball_and_load_adds_unbalance():
    """A gap so large that only the ball in the load direction touches: δ = (W/Kb)^(2/3),
    so 8 × the load gives 4 × the deflection; with a small gap the neighbours share the load
    and the deflection is smaller. The unbalance force m_d e ω²/2 adds to the weight share."""
    d1 = hertz_deflection_m(1000.0, 300e-6, JIS)
    d8 = hertz_deflection_m(8000.0, 300e-6, JIS)
    assert d1 == pytest.approx((1000.0 / JIS.hertz_constant_n_per_m1_5) ** (2 / 3), rel=1e-6)
    assert d8 / d1 == pytest.approx(4.0, rel=1e-6)
    assert hertz_deflection_m(8000.0, 10e-6, JIS) < 0.9 * d8
    assert hertz_deflection_m(0.0, 1e-5, JIS) == 0.0
    w = bearing_load_n(disc_mass_kg=32.1, journal_mass_kg=4.0, gravity_m_per_s2=9.81,
                       eccentricity_m=100e-6, shaft_hz=50.0)
    assert w == pytest.approx(196.7 + 32.1 * 100e-6 * (2 * 3.141592653589793 * 50) ** 2 / 2,
                              rel=1e-3)
    with pytest.raises(ParameterError, match="load_n"):
        hertz_deflection_m(-1.0, 1e-5, JIS)


# ---- h5 (issue 15): the VC modulation a nominal gap allows ---------------------------------


def test_sink_over_the_cage_angle_is_the_contact_equilibrium_and_averages_to_the_static_sink():
    """Every angle's sink solves Σ Kb (r cos θ_j − γ)^1.5 cos θ_j = W; with a ball in the load
    direction (φ = 0) it is γ + δ(W); the mean over the pitch is position.static_sink_m."""
    import math

    import numpy as np

    from fault_analyzer_node.clearance import sink_over_cage_angle_m
    from fault_analyzer_node.position import static_sink_m

    w, gap = 196.7, 10e-6
    r = sink_over_cage_angle_m(w, gap, JIS, n_angles=32)
    phi = np.arange(32) / 32 * 2 * math.pi / JIS.n_balls
    c = np.cos(phi[:, None] + 2 * math.pi * np.arange(JIS.n_balls)[None, :] / JIS.n_balls)
    force = JIS.hertz_constant_n_per_m1_5 * np.sum(
        np.maximum(r[:, None] * c - gap, 0.0) ** 1.5 * c, axis=1)
    assert force == pytest.approx(np.full(32, w), rel=1e-9)
    assert r[0] == pytest.approx(gap + hertz_deflection_m(w, gap, JIS), rel=1e-9)
    assert float(np.mean(r)) == pytest.approx(static_sink_m(w, gap, JIS, n_angles=32), rel=1e-9)


def test_a_looser_bearing_modulates_the_journal_more_and_the_bound_covers_every_gap():
    """Fewer balls carry the load as the gap grows against δ(W): the VC line grows from
    0.23 µm at 10 µm to 2.5 µm at 80 µm on the JIS 6306 rotor (not monotonically: one- and
    two-ball support alternate, 20 µm gives 0.05 µm). The bound up to an alarm gap is the
    largest line of any smaller gap, so it never lies below the line at the nominal gap."""
    from fault_analyzer_node.clearance import nominal_vc_bound_m, vc_line_m

    w = 196.7
    lines = {g: vc_line_m(w, g * 1e-6, JIS) for g in (10, 20, 40, 80)}
    assert lines[10] == pytest.approx(0.227e-6, rel=0.02)
    assert lines[20] < 0.3 * lines[10]
    assert lines[40] > 3 * lines[10] and lines[80] > 2.5 * lines[40]
    bound = nominal_vc_bound_m(JIS, loads_n=(w,), gap_limit_m=30e-6, n_harmonics=2)
    assert bound.shape == (2,) and bound[0] >= max(lines[10], lines[20])
    assert bound[0] < lines[80] / 5
    with pytest.raises(ParameterError, match="loads_n"):
        nominal_vc_bound_m(JIS, loads_n=(), gap_limit_m=30e-6)


def test_vc_modulation_evidence_applies_below_the_quasi_static_limit_only():
    """The journals' largest VC line against the bound; no evidence without a VC line on the
    journals or when f_vc is beyond the quasi-static limit of the disc mode (199 Hz for the
    JIS 6306 rotor: k1 = 2.5e7 N/m per half, m_d = 32.1 kg)."""
    from fault_analyzer_node.clearance import vc_modulation_evidence

    kw = {"bearing": load_preset("jis6306", radial_gap_m=10e-6), "disc_mass_kg": 32.1,
          "journal_mass_kg": 4.0, "shaft_stiffness_n_per_m": 2.5e7, "gravity_m_per_s2": 9.81,
          "eccentricity_m": 0.0, "shaft_hz": 20.0, "gap_ratio": 1.5,
          "quasi_static_ratio": 0.4, "n_harmonics": 2}
    levels = {"journal_l_y": {1: 2.0e-6, 2: 0.1e-6}, "journal_r_y": {1: 1.5e-6}}
    vm = vc_modulation_evidence(levels, ("journal_l_y", "journal_r_y"), vc_hz=60.0, **kw)
    assert vm is not None and vm.channel == "journal_l_y"
    assert vm.natural_hz == pytest.approx(198.6, abs=0.5)
    assert vm.measured_m == (2.0e-6, 0.1e-6)
    assert vm.ratio_db == pytest.approx(vm.ratios_db[0]) and vm.ratio_db > 10.0
    assert "VC line 2000 nm" in vm.text()
    assert vc_modulation_evidence(levels, ("journal_l_y",), vc_hz=90.0, **kw) is None
    assert vc_modulation_evidence({"disc_y": {1: 2e-6}}, ("journal_l_y",), vc_hz=60.0,
                                  **kw) is None
