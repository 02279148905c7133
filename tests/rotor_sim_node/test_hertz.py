"""Hertz constant of one ball (docs/model.md §1.3, §8 check 13)."""

from __future__ import annotations

import pytest

from rotor_sim_node.hertz import ball_hertz_constant, point_contact_constant
from rotorcm.errors import ParameterError

# JIS 6306 from r = 40.1, R = 63.9 mm read as diameters (docs/model.md §1.1)
DB, DP = 11.9e-3, 52.0e-3


def test_jis6306_ball_constant_check13():
    """Check 13: Ki ≈ 3.2e10, Ko ≈ 3.3e10, Kb ≈ 1.15e10 N/m^1.5 (literature uses 1.334e10)."""
    ry = 0.52 * DB / (2 * 0.52 - 1)
    ki = point_contact_constant(0.5 * DB * (1 - DB / DP), ry)
    ko = point_contact_constant(0.5 * DB * (1 + DB / DP), ry)
    assert ki == pytest.approx(3.2e10, rel=0.02) and ko == pytest.approx(3.3e10, rel=0.02)
    kb = ball_hertz_constant(DB, DP)
    assert 1.1e10 <= kb <= 1.2e10
    assert kb == pytest.approx((ki ** (-2 / 3) + ko ** (-2 / 3)) ** -1.5, rel=1e-12)


def test_series_constant_is_below_both_contacts_and_scales_with_modulus():
    """Two contacts in series are softer than either; K ∝ E' (Hertz)."""
    kb = ball_hertz_constant(DB, DP)
    ry = 0.52 * DB / 0.04
    assert kb < point_contact_constant(0.5 * DB * (1 - DB / DP), ry)
    assert ball_hertz_constant(DB, DP, youngs_modulus_pa=416e9) == pytest.approx(2 * kb)


@pytest.mark.parametrize(("kw", "name"), [
    (dict(ball_diameter_m=0.0, pitch_diameter_m=DP), "ball_diameter_m"),
    (dict(ball_diameter_m=DB, pitch_diameter_m=DB / 2), "pitch_diameter_m"),
    (dict(ball_diameter_m=DB, pitch_diameter_m=DP, conformity=0.5), "conformity"),
    (dict(ball_diameter_m=DB, pitch_diameter_m=DP, poisson_ratio=0.5), "poisson_ratio"),
    (dict(ball_diameter_m=DB, pitch_diameter_m=DP, youngs_modulus_pa=float("nan")),
     "youngs_modulus_pa"),
])
def test_invalid_inputs(kw, name):
    with pytest.raises(ParameterError, match=name):
        ball_hertz_constant(**kw)
