"""Bifurcation sweeps: continuation, exact sections, parallel segments, files, CLI errors."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.params import SimParams
from rotorcm.apps.cli.main import main
from rotorcm.apps.sweep import SectionKind, auto_section, run_sweep, save_sweep
from rotorcm.errors import ParameterError

BASE = SimParams.from_preset("jis6306", eccentricity_m=0.0)
KW = dict(n_points=20, discard_revolutions=20.0, min_discard_s=0.2)


def test_auto_section_follows_the_forcing():
    """docs/model.md §5: T_vc section for a balanced healthy rotor, keyphasor with unbalance."""
    assert auto_section(BASE) is SectionKind.VC
    assert auto_section(BASE.with_updates(eccentricity_m=1e-5)) is SectionKind.SHAFT
    assert auto_section(BASE.with_updates(inner_waviness_pmax_m=1e-6)) is SectionKind.SHAFT


def test_sweep_is_a_continued_run():
    """workers=1: value k starts from the final state of value k−1 (same as a manual run)."""
    vals = [20.0, 22.0]
    res = run_sweep(BASE, "shaft_speed_hz", vals, workers=1, **KW)
    assert res.x_m.shape == (2, 20) and res.section is SectionKind.VC
    # manual continuation with the same chunking as the sweep
    from rotorcm.apps import sweep as sw

    rotor = BallBearingRotor(BASE.with_updates(shaft_speed_hz=20.0), sample_rate_hz=sw._SWEEP_FS)
    for v in vals:
        rotor.update(shaft_speed_hz=v)
        rotor.advance(round(max(0.2, 20.0 / v) * sw._SWEEP_FS))
        pts = sw._collect(rotor, SectionKind.VC, 20)
    np.testing.assert_allclose(res.x_m[1], pts[:, 0], rtol=0, atol=1e-15)
    # healthy balanced rotor: a period-1 point in the T_vc section (docs/model.md §4.4)
    assert np.ptp(res.x_m, axis=1).max() < 1e-3 * np.abs(res.x_m).max()


def test_parallel_segments_and_files(tmp_path):
    """Two workers split the range in contiguous segments; npz/csv hold the same numbers."""
    vals = np.linspace(20.0, 26.0, 4)
    res = run_sweep(BASE, "shaft_speed_hz", vals, workers=2, **KW)
    assert res.segments == [(0, 2), (2, 4)]
    serial_first = run_sweep(BASE, "shaft_speed_hz", vals[2:], workers=1, **KW)
    np.testing.assert_allclose(res.x_m[2:], serial_first.x_m, atol=1e-15)
    files = save_sweep(res, tmp_path / "bif", plot=tmp_path / "bif.png")
    assert [f.name for f in files] == ["bif.npz", "bif.csv", "bif.png"]
    data = np.load(files[0])
    np.testing.assert_array_equal(data["x_m"], res.x_m)
    table = np.loadtxt(files[1], delimiter=",", skiprows=1)
    assert table.shape == (4 * 20, 5)
    np.testing.assert_allclose(table[:, 2].reshape(4, 20), res.x_m, rtol=1e-9)


def test_invalid_sweeps_raise():
    with pytest.raises(ParameterError, match="nope"):
        run_sweep(BASE, "nope", [1.0])
    with pytest.raises(ParameterError, match="radial_gap_m"):
        run_sweep(BASE, "radial_gap_m", [1e-5, -1e-6])
    with pytest.raises(ParameterError, match="values"):
        run_sweep(BASE, "radial_gap_m", [])


def test_cli_sweep(tmp_path, capsys):
    """``rotorcm sweep`` writes the files; user errors exit 1 with ERROR and no traceback."""
    out = tmp_path / "s"
    rc = main(["sweep", "--param", "speed_rpm", "--from", "1200", "--to", "1260", "--steps", "2",
               "--set", "eccentricity_m=0", "--points", "5", "--discard-rev", "10",
               "--workers", "1", "--out", str(out)])
    assert rc == 0 and (tmp_path / "s.npz").exists() and (tmp_path / "s.csv").exists()
    np.testing.assert_allclose(np.load(tmp_path / "s.npz")["values"], [20.0, 21.0])
    assert main(["sweep", "--param", "nope", "--from", "1", "--to", "2", "--steps", "2",
                 "--out", str(out)]) == 1
    assert main(["sweep", "--param", "eccentricity_m", "--from", "0", "--to", "1",
                 "--steps", "0", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "ERROR: invalid parameter nope" in err and "--steps must be >= 1" in err
    assert "Traceback" not in err


def test_sweep_on_study_engine_equals_serial_segments():
    """workers=2 on the Dask engine gives exactly the numbers of the same segments run
    serially: the segments, not the workers, define the result (issue 10)."""
    base = SimParams.from_preset("jis6306", eccentricity_m=2e-5, symmetric=True)
    values = [20.0, 22.0, 24.0, 26.0]
    kw = {"n_points": 4, "discard_revolutions": 5.0, "min_discard_s": 0.05, "segments": 2}
    serial = run_sweep(base, "shaft_speed_hz", values, workers=1, **kw)
    engine = run_sweep(base, "shaft_speed_hz", values, workers=2, **kw)
    assert serial.segments == engine.segments == [(0, 2), (2, 4)]
    np.testing.assert_array_equal(serial.x_m, engine.x_m)
    np.testing.assert_array_equal(serial.vx_m_per_s, engine.vx_m_per_s)
