"""Time-domain report figures: time history, orbit, Poincaré section, phase portraits.

These are the seed figures (a), (c), (d) of docs/model.md §4.3 and the phase portraits of seed 000.
Each function takes arrays in SI units (the stored unit, scaled for display by
:mod:`rotorcm.apps.report.units`) and returns a :class:`matplotlib.figure.Figure`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from rotorcm.apps.report._mpl import new_figure, style
from rotorcm.apps.report.palette import FAMILY_COLOURS, TRACE, TRACE_2, LineKind
from rotorcm.apps.report.units import display_unit

__all__ = ["orbit_figure", "phase_portrait_figure", "poincare_figure", "time_history_figure"]


def time_history_figure(
    t_s: np.ndarray,
    channels: list[tuple[str, np.ndarray]],
    *,
    unit: str,
    title: str,
    keyphasor_s: np.ndarray | None = None,
) -> Figure:
    """(a) Time history: one panel per channel, time in ms.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample times from the first shown sample (s).
    channels : list of (name, ndarray)
        Channel name and samples (stored unit).
    unit : str
        Stored unit (``m``, ``m/s``, ``m/s^2`` …).
    title : str
        Figure title.
    keyphasor_s : ndarray, optional
        Once-per-turn instants in the same time base (s), drawn as ticks.

    Returns
    -------
    Figure
    """
    du = display_unit(unit)
    with style():
        fig = new_figure(8.0, 1.6 + 1.5 * len(channels))
        axes = fig.subplots(len(channels), 1, sharex=True, squeeze=False)[:, 0]
        t_ms = np.asarray(t_s) * 1e3
        for i, (ax, (name, x)) in enumerate(zip(axes, channels, strict=True)):
            ax.plot(t_ms, np.asarray(x) * du.factor, color=TRACE if i % 2 == 0 else TRACE_2,
                    lw=0.8)
            ax.set_ylabel(f"{name} ({du.label})")
            if keyphasor_s is not None and keyphasor_s.size:
                kp = np.asarray(keyphasor_s) * 1e3
                kp = kp[(kp >= t_ms[0]) & (kp <= t_ms[-1])]
                ax.plot(kp, np.full(kp.size, 0.02), transform=ax.get_xaxis_transform(),
                        ls="none", marker="|", ms=6, color=FAMILY_COLOURS[LineKind.SHAFT],
                        label="keyphasor (once per turn)")
        if keyphasor_s is not None and keyphasor_s.size:
            axes[0].legend(loc="upper right")
        axes[-1].set_xlabel("time (ms)")
        axes[0].set_title(title)
    return fig


def orbit_figure(
    x: np.ndarray,
    y: np.ndarray,
    *,
    unit: str,
    title: str,
    marks: tuple[np.ndarray, np.ndarray] | None = None,
) -> Figure:
    """(c) Orbit of the shaft centre: y against x, equal axes.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Horizontal and vertical displacement (stored unit).
    marks : (ndarray, ndarray), optional
        Points to mark on the orbit (e.g. the keyphasor instants).
    """
    du = display_unit(unit)
    with style():
        fig = new_figure(5.2, 5.0)
        ax = fig.subplots()
        ax.plot(np.asarray(x) * du.factor, np.asarray(y) * du.factor, color=TRACE, lw=0.6)
        if marks is not None and marks[0].size:
            ax.plot(marks[0] * du.factor, marks[1] * du.factor, ls="none", marker="o", ms=3,
                    color=FAMILY_COLOURS[LineKind.SHAFT], label="once per turn")
            ax.legend(loc="upper right")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"x, horizontal ({du.label})")
        ax.set_ylabel(f"y, vertical up ({du.label})")
        ax.set_title(title)
    return fig


def poincare_figure(
    px: np.ndarray,
    py: np.ndarray,
    *,
    xlabel: str,
    ylabel: str,
    x_unit: str,
    y_unit: str,
    title: str,
    motion: str | None = None,
) -> Figure:
    """(d) Poincaré section: the section points, one dot per section instant.

    Parameters
    ----------
    px, py : ndarray, shape (m,)
        Section coordinates (stored units ``x_unit``, ``y_unit``).
    xlabel, ylabel : str
        Axis names without unit.
    motion : str, optional
        Motion type to print on the figure (e.g. ``period-1``).
    """
    dx, dy = display_unit(x_unit), display_unit(y_unit)
    with style():
        fig = new_figure(5.2, 5.0)
        ax = fig.subplots()
        ax.plot(np.asarray(px) * dx.factor, np.asarray(py) * dy.factor, ls="none", marker=".",
                ms=4, color=TRACE)
        ax.set_xlabel(f"{xlabel} ({dx.label})")
        ax.set_ylabel(f"{ylabel} ({dy.label})")
        if x_unit == y_unit:
            ax.set_aspect("equal", adjustable="datalim")
        _pad_limits(ax, np.asarray(px) * dx.factor, np.asarray(py) * dy.factor)
        ax.set_title(title)
        text = f"{px.size} points" + (f"; motion: {motion}" if motion else "")
        ax.text(0.02, 0.02, text, transform=ax.transAxes, fontsize=9, va="bottom",
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"})
    return fig


def _pad_limits(ax: object, x: np.ndarray, y: np.ndarray) -> None:
    """Keep a section that collapses to a point readable (limits ± a visible span)."""
    for arr, setter in ((x, ax.set_xlim), (y, ax.set_ylim)):  # type: ignore[attr-defined]
        lo, hi = float(np.min(arr)), float(np.max(arr))
        span = hi - lo
        ref = max(abs(lo), abs(hi), 1e-12)
        if span < 1e-3 * ref:
            half = max(1e-3 * ref, 1e-9)
            setter(lo - half, hi + half)


def phase_portrait_figure(
    pairs: list[tuple[str, np.ndarray, np.ndarray]],
    *,
    unit: str,
    velocity_unit: str,
    title: str,
    velocity_source: str,
) -> Figure:
    """Phase portraits, one panel per coordinate: velocity against displacement.

    Parameters
    ----------
    pairs : list of (name, displacement, velocity)
        Coordinate name and its samples (stored units).
    unit, velocity_unit : str
        Stored units of displacement and velocity.
    velocity_source : str
        How the velocity was obtained (printed in the axis label).
    """
    du, dv = display_unit(unit), display_unit(velocity_unit)
    with style():
        fig = new_figure(4.2 * len(pairs), 4.2)
        axes = fig.subplots(1, len(pairs), squeeze=False)[0]
        for i, (ax, (name, q, v)) in enumerate(zip(axes, pairs, strict=True)):
            ax.plot(np.asarray(q) * du.factor, np.asarray(v) * dv.factor,
                    color=TRACE if i % 2 == 0 else TRACE_2, lw=0.5)
            ax.set_xlabel(f"{name} ({du.label})")
            ax.set_ylabel(f"{name} velocity ({dv.label})")
        fig.suptitle(f"{title} (velocity {velocity_source})")
    return fig
