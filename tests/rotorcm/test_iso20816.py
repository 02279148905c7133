"""ISO 20816-3 zone boundaries: data table, zone at and around each boundary, bad input."""

from __future__ import annotations

import math

import pytest

from rotorcm.errors import ParameterError
from rotorcm.iso20816 import (
    Foundation,
    MachineGroup,
    Zone,
    ZoneLimits,
    iso_table,
    shaft_limits,
    zone_limits,
)

#: ISO 20816-3:2022 Annex A (= ISO 10816-3) velocity r.m.s. boundaries A/B, B/C, C/D (mm/s)
TABLE_MM_S = {("group1", "rigid"): (2.3, 4.5, 7.1), ("group1", "flexible"): (3.5, 7.1, 11.0),
              ("group2", "rigid"): (1.4, 2.8, 4.5), ("group2", "flexible"): (2.3, 4.5, 7.1)}


def test_table_states_its_source_and_band():
    t = iso_table()
    assert "ISO 20816-3" in t["source"] and t["unit"] == "mm/s"
    assert t["band_hz"] == [10.0, 1000.0]


@pytest.mark.parametrize(("group", "foundation"), list(TABLE_MM_S))
def test_zone_at_and_around_each_boundary(group, foundation):
    lim = zone_limits(group, foundation)
    ab, bc, cd = (v * 1e-3 for v in TABLE_MM_S[group, foundation])
    assert (lim.ab_m_s, lim.bc_m_s, lim.cd_m_s) == pytest.approx((ab, bc, cd), rel=1e-12)
    eps = 1e-9
    for limit, below, above in ((ab, Zone.A, Zone.B), (bc, Zone.B, Zone.C),
                                (cd, Zone.C, Zone.D)):
        assert lim.zone(limit - eps) is below
        assert lim.zone(limit) is below  # a boundary is the upper limit of the lower zone
        assert lim.zone(limit + eps) is above
    assert lim.zone(0.0) is Zone.A and lim.zone(1.0) is Zone.D
    assert lim.machine_group is MachineGroup(group) and lim.foundation is Foundation(foundation)


def test_zone_rank_orders_zones():
    assert [z.rank for z in (Zone.A, Zone.B, Zone.C, Zone.D)] == [0, 1, 2, 3]


def test_bad_group_foundation_and_level_are_parameter_errors():
    with pytest.raises(ParameterError, match="machine_group"):
        zone_limits("group3", "rigid")
    with pytest.raises(ParameterError, match="foundation"):
        zone_limits("group1", "soft")
    with pytest.raises(ParameterError, match="velocity_rms_m_s"):
        zone_limits().zone(float("nan"))
    with pytest.raises(ParameterError, match="velocity_rms_m_s"):
        zone_limits().zone(-1e-3)
    with pytest.raises(ParameterError, match="bc_m_s"):
        ZoneLimits(ab_m_s=3e-3, bc_m_s=2e-3, cd_m_s=4e-3)


@pytest.mark.parametrize("rpm", [1500.0, 3000.0, 3600.0])
def test_shaft_displacement_boundaries_follow_k_over_root_n(rpm):
    """ISO 7919-3 relative shaft vibration: 4800, 9000, 13200 um / sqrt(n r/min)."""
    lim = shaft_limits(rpm / 60.0)
    root = math.sqrt(rpm)
    want = (4800e-6 / root, 9000e-6 / root, 13200e-6 / root)
    assert (lim.ab_m, lim.bc_m, lim.cd_m) == pytest.approx(want, rel=1e-12)
    for limit, below, above in ((lim.ab_m, Zone.A, Zone.B), (lim.bc_m, Zone.B, Zone.C),
                                (lim.cd_m, Zone.C, Zone.D)):
        assert lim.zone(limit) is below and lim.zone(limit * (1 + 1e-9)) is above
    assert "ISO 7919-3" in lim.source
    with pytest.raises(ParameterError, match="shaft_hz"):
        shaft_limits(0.0)
