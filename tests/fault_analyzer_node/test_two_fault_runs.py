"""Two-fault runs: a bearing fault beside an unbalance must be reported with it (h3, issue 15).

Simulated with the benchmark's own machine draw (``rotorcm.apps.study.accuracy``), a case
drawn around (not from) the benchmark's misses: an SKF 6205 with a 20 µm unbalance at
3420 rpm and an inner-race spall, displacement only, no baseline, no journal probes.
"""

from __future__ import annotations

from rotorcm.apps.study.accuracy import Scenario, run_scenario


def test_inner_spall_beside_an_unbalance_is_reported_with_it():
    """The largest-RMS channel is the disc, where the 1X and its torus hold the line energy;
    the journal whose lines the spall holds most of shows its lattice h·BPFI + l·f_s. Before
    (09b35ce and earlier): unbalance 0.95 and a false inner-race waviness 0.77, no spall."""
    sc = Scenario(index=0, geometry="skf6205", speed_hz=57.0, gap_m=8e-6, residual_m=2e-6,
                  faults=("unbalance", "inner_race_defect"),
                  overrides={"eccentricity_m": 20e-6, "inner_spall_depth_m": 12e-6,
                             "inner_spall_width_rad": 0.04, "inner_spall_angle_rad": 2.0},
                  size_u=0.6, sensors="d", baseline=False, journal=False, noise_frac=0.04,
                  seed=4242)
    out = run_scenario(sc, calibrated=False)
    assert not out.error and not out.declinable and not out.hidden, (out.error, out.declinable,
                                                                   out.hidden)
    types = [t for t, _ in out.calls]
    assert "unbalance" in types and "inner_race_defect" in types, out.calls
    assert out.type_right and out.location_right
