"""Time-domain figures: plotted values in display units, collapsed sections stay visible."""

from __future__ import annotations

import numpy as np

from rotorcm.apps.report import timefigs


def test_time_history_in_micrometres_and_milliseconds():
    """A 2 µm sine over 0.1 s is drawn as ±2 (µm) against 0…100 (ms); keyphasor ticks
    inside the window only."""
    t = np.arange(1000) / 10_000.0
    x = 2e-6 * np.sin(2 * np.pi * 50 * t)
    fig = timefigs.time_history_figure(t, [("disc_x", x)], unit="m", title="t",
                                       keyphasor_s=np.array([-0.01, 0.02, 0.04, 0.5]))
    ax = fig.axes[0]
    np.testing.assert_allclose(ax.lines[0].get_ydata(), x * 1e6)
    assert ax.lines[0].get_xdata()[-1] == np.float64(t[-1] * 1e3)
    np.testing.assert_allclose(ax.lines[1].get_xdata(), [20.0, 40.0])
    assert ax.get_ylabel() == "disc_x (µm)" and ax.get_xlabel() == "time (ms)"


def test_period_one_section_is_not_a_degenerate_axis():
    """All section points equal (period-1): the axes keep a visible span around the point."""
    px = np.full(50, 3e-6)
    py = np.full(50, -1e-5)
    fig = timefigs.poincare_figure(px, py, xlabel="x", ylabel="y", x_unit="m", y_unit="m",
                                   title="p", motion="period-1")
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    assert lo < 3.0 < hi and hi - lo > 0
    assert any("period-1" in tx.get_text() for tx in ax.texts)


def test_phase_portrait_units():
    """Velocity axis in mm/s for a displacement in m (and the source in the title)."""
    t = np.arange(200) / 1000.0
    q = 1e-5 * np.sin(2 * np.pi * 10 * t)
    v = 1e-5 * 2 * np.pi * 10 * np.cos(2 * np.pi * 10 * t)
    fig = timefigs.phase_portrait_figure([("disc_x", q, v)], unit="m", velocity_unit="m/s",
                                         title="P", velocity_source="from topic v")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "disc_x velocity (mm/s)"
    np.testing.assert_allclose(np.max(ax.lines[0].get_ydata()), 2 * np.pi * 10 * 1e-2,
                               rtol=1e-3)
