"""Bifurcation diagrams: data forms, file formats, plotting a small simulated sweep."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib import image as mpimg

from rotorcm.apps.report.bifurcation import (
    BifurcationError,
    from_arrays,
    load_bifurcation,
    parameter_axis,
    plot_bifurcation,
)


def test_grid_form_becomes_long_form():
    """(n, k) samples with NaN padding: n·k rows, NaNs not counted as points."""
    s = np.array([[1.0, 2.0, np.nan], [3.0, np.nan, np.nan]])
    d = from_arrays("shaft_speed_hz", [10.0, 20.0], s, cases=["a", "b"])
    np.testing.assert_array_equal(d.values, [10, 10, 10, 20, 20, 20])
    assert d.n_points == 3 and d.case_labels == ["a", "b"]
    with pytest.raises(BifurcationError, match="need 2 parameter values"):
        from_arrays("x", [1.0, 2.0, 3.0], s)


def test_parameter_axis_units():
    """Axis labels and display factors come from the SI suffix of the name."""
    assert parameter_axis("shaft_speed_hz") == (1.0, "shaft speed (Hz)")
    assert parameter_axis("radial_gap_m") == (1e6, "radial gap (µm)")
    assert parameter_axis("disc_mass_kg")[1] == "disc mass (kg)"


def test_npz_and_csv_round_trip(tmp_path):
    """The same data read back from .npz and .csv (long form, with cases)."""
    v = np.repeat([5.0, 6.0], 4)
    s = np.linspace(-1e-5, 1e-5, 8)
    c = np.array(["lin"] * 4 + ["cubic"] * 4)
    np.savez(tmp_path / "s.npz", values=v, samples=s, case=c, parameter="shaft_speed_hz")
    with (tmp_path / "s.csv").open("w") as fh:
        fh.write("shaft_speed_hz,case,disc_x_m,disc_vx_m_per_s\n")
        fh.writelines(f"{a},{b},{x},9.9\n" for a, b, x in zip(v, c, s, strict=True))
    for name in ("s.npz", "s.csv"):
        d = load_bifurcation(tmp_path / name)
        assert d.parameter == "shaft_speed_hz" and d.n_points == 8
        np.testing.assert_allclose(d.samples, s)
        assert d.case_labels == ["lin", "cubic"]
    with pytest.raises(BifurcationError, match="not found"):
        load_bifurcation(tmp_path / "none.npz")
    (tmp_path / "x.txt").write_text("1")
    with pytest.raises(BifurcationError, match="unknown sweep data format"):
        load_bifurcation(tmp_path / "x.txt")


def test_empty_data_cannot_be_drawn(tmp_path):
    """All-NaN samples raise instead of saving an empty picture."""
    d = from_arrays("shaft_speed_hz", [1.0, 2.0], [np.nan, np.nan])
    with pytest.raises(BifurcationError, match="no finite sample"):
        plot_bifurcation(d, tmp_path / "b.png")
    assert not (tmp_path / "b.png").exists()


def test_small_simulated_sweep_plot(tmp_path):
    """Three speeds × two cases (linear / cubic shaft) of the ball-bearing rotor, 20
    once-per-turn samples of x_d each: the data file holds 3·2·20 points and the PNG is
    drawn with one panel per case."""
    from rotor_sim_node.ball_rotor import simulate
    from rotor_sim_node.params import SimParams

    speeds = [40.0, 45.0, 50.0]
    n_keep = 20
    rows = []
    for case, k3 in (("linear shaft", 0.0), ("cubic shaft", 1e16)):
        for f in speeds:
            p = SimParams.from_preset("jis6306", shaft_speed_hz=f, cubic_stiffness_n_per_m3=k3)
            chunk = simulate(p, (n_keep + 0.5) / f, 20 * 64 * f / 20, discard_s=0.3)
            xd = chunk.keyphasor_states[:n_keep, 0]
            assert xd.size == n_keep
            rows += [(f, case, x) for x in xd]
    np.savez(tmp_path / "sweep.npz", values=[r[0] for r in rows],
             samples=[r[2] for r in rows], case=[r[1] for r in rows],
             parameter="shaft_speed_hz", coordinate="disc x")
    d = load_bifurcation(tmp_path / "sweep.npz")
    assert d.n_points == len(speeds) * 2 * n_keep
    out = plot_bifurcation(d, tmp_path / "bif.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    h, w = mpimg.imread(out).shape[:2]
    assert w >= 600 and h >= 400


def test_study_results_to_bifurcation_report(tmp_path):
    """`rotorcm study run` (3 speeds × 2 waviness amplitudes, 30 kept turns, keyphasor
    section) then `rotorcm report RESULTS -o DIR`: the diagram holds 3·2·30 points in two
    panels, and the HTML links it."""
    from rotorcm.apps.cli.main import main

    study = tmp_path / "s.yaml"
    study.write_text(
        "name: small\nmodel: ball_bearing\npreset: jis6306\nseed: 0\n"
        "fixed: {eccentricity_m: 0.0}\n"
        "sweep:\n  - parameter: shaft_speed_hz\n"
        "    grid: {from: 20.0, to: 40.0, steps: 3, spacing: linear}\n"
        "  - parameter: outer_waviness_pmax_m\n    values: [0.0, 1.0e-6]\n"
        "simulation: {transient_revolutions: 40, continued_transient_revolutions: 20,\n"
        "  kept_revolutions: 30, samples_per_revolution: 64, section: keyphasor}\n"
        "keep: {poincare: [disc_x], motion: false, lines: false, amplitude: [],\n"
        "  diagnosis: false}\n"
        "execution: {points_per_task: 3, continuation: true}\noutput: res\n")
    assert main(["study", "run", str(study), "--serial", "--no-progress"]) == 0
    assert main(["report", str(tmp_path / "res"), "-o", str(tmp_path / "out")]) == 0
    from rotorcm.apps.report.bifurcation import load_bifurcation

    d = load_bifurcation(tmp_path / "res")
    assert d.n_points == 3 * 2 * 30
    assert d.case_labels == ["outer waviness pmax = 0 µm", "outer waviness pmax = 1 µm"]
    html = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "src='bifurcation.png'" in html
    assert (tmp_path / "out" / "bifurcation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_reads_rotorcm_sweep_files(tmp_path):
    """The .npz layout of `rotorcm sweep` (param name, values (n,), x_m (n, k), section)."""
    x = np.arange(12, dtype=float).reshape(4, 3) * 1e-6
    np.savez(tmp_path / "sw.npz", param="shaft_speed_hz", values=[10.0, 20.0, 30.0, 40.0],
             x_m=x, y_m=x, vx_m_per_s=x, section="vc")
    d = load_bifurcation(tmp_path / "sw.npz")
    assert d.parameter == "shaft_speed_hz" and d.n_points == 12
    assert d.coordinate == "disc x (vc section)"
    np.testing.assert_allclose(d.samples, x.ravel())
