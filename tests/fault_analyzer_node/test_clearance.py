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
