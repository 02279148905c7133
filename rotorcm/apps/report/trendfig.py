"""Trend figure: velocity r.m.s. against time over the ISO 20816 zones, with the alarm
limits in force and the windows in alert or danger marked (``rotorcm trend show --plot``,
the trend page of ``rotorcm report --trend-db``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from rotorcm.apps.report._mpl import new_figure, style
from rotorcm.trend.alarms import AlarmConfig, AlarmLevel, AlarmState

__all__ = ["trend_figure"]

_ZONE_COLOURS = {"A": "#d9f0d3", "B": "#f7f7c4", "C": "#fde0c5", "D": "#f8c8c8"}


def trend_figure(rows: list[Any], states: list[AlarmState], config: AlarmConfig,
                 path: str | Path, *, limits: Any = None) -> Path:
    """Write the trend figure of ``rows`` (TrendRow) and their alarm ``states`` to ``path``
    (format from the suffix; PNG by default). ``limits`` (ZoneLimits) shades the zones;
    default the ISO boundaries behind ``config``'s absolute limits."""
    t = np.array([r.time_ns // 10**6 for r in rows], dtype="datetime64[ms]")  # UTC
    v = np.array([r.velocity_rms_mm_s for r in rows], dtype=float)
    alert = np.array([s.alert for s in states], dtype=float)
    danger = np.array([s.danger for s in states], dtype=float)
    with style():
        fig = new_figure(9.0, 4.2)
        ax = fig.add_subplot()
        top = float(np.nanmax(np.concatenate([v, alert[np.isfinite(alert)],
                                              danger[np.isfinite(danger)]]))) * 1.15
        top = top if math.isfinite(top) and top > 0 else 1.0
        if limits is not None:
            bounds = [0.0, limits.ab_m_s * 1e3, limits.bc_m_s * 1e3, limits.cd_m_s * 1e3,
                      max(top, limits.cd_m_s * 1e3 * 1.2)]
            for zone, lo, hi in zip("ABCD", bounds[:-1], bounds[1:], strict=True):
                ax.axhspan(lo, hi, color=_ZONE_COLOURS[zone], zorder=0)
                ax.text(1.005, (lo + hi) / 2, zone, transform=ax.get_yaxis_transform(),
                        va="center", fontsize=9)
            top = bounds[-1]
        ax.plot(t, v, marker="o", ms=3, lw=1.2, color="#333333",
                label=f"{config.quantity} ({config.unit})")
        ax.step(t, alert, where="post", color="#e08214", lw=1.0, ls="--", label="alert limit")
        ax.step(t, danger, where="post", color="#b2182b", lw=1.0, ls="--", label="danger limit")
        for level, colour in ((AlarmLevel.ALERT, "#e08214"), (AlarmLevel.DANGER, "#b2182b")):
            idx = [k for k, s in enumerate(states) if s.level is level]
            if idx:
                ax.scatter(t[idx], v[idx], s=30, color=colour, zorder=3,
                           label=f"in {level.name.lower()}")
        ax.set_ylim(0.0, top)
        ax.set_ylabel(f"{config.quantity} ({config.unit})")
        ax.set_xlabel("time (UTC)")
        ax.legend(loc="upper left", fontsize=8)
        fig.autofmt_xdate()
        out = Path(path)
        fig.savefig(out, format=out.suffix.lstrip(".") or "png")
    return out
