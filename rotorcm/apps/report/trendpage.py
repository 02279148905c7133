"""Trend page of ``rotorcm report --trend-db FILE --machine ID``: ``DIR/trend.html`` with the
velocity r.m.s. against time over the ISO 20816 zones and the alarm limits
(:mod:`~rotorcm.apps.report.trendfig`, ``DIR/trend.png``) and the table of windows with
zone, top hypothesis and alarm state; a bag report in the same directory links to it."""

from __future__ import annotations

import datetime as _dt
from html import escape
from pathlib import Path

from rotorcm import __version__
from rotorcm.apps.report.trendfig import trend_figure
from rotorcm.iso20816 import ZoneLimits
from rotorcm.trend.alarms import AlarmConfig, AlarmState
from rotorcm.trend.store import TrendRow

__all__ = ["link_trend_page", "write_trend_page"]

_CSS = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:"
        "collapse;font-size:13px}td,th{border:1px solid #ccc;padding:2px 6px}"
        ".alert{background:#fde0c5}.danger{background:#f8c8c8}")


def write_trend_page(out_dir: str | Path, machine: str, rows: list[TrendRow],
                     alarms: list[tuple[AlarmState | None, dict[str, AlarmState]]],
                     velocity: list[AlarmState], config: AlarmConfig, limits: ZoneLimits,
                     *, db: str | Path) -> Path:
    """Write ``trend.png`` (velocity RMS with its alarm states ``velocity`` and limits of
    ``config``) and ``trend.html`` (every row with its worst alarm of ``alarms``) into
    ``out_dir``; returns the HTML path."""
    out = Path(out_dir)
    trend_figure(rows, velocity, config, out / "trend.png", limits=limits)
    body = []
    for r, (worst, _) in zip(rows, alarms, strict=True):
        when = _dt.datetime.fromtimestamp(r.time_ns * 1e-9, _dt.UTC).strftime("%Y-%m-%d %H:%M")
        fault = (f"{r.top_fault} ({r.top_confidence:.2f}, size {r.top_severity:.2f})"
                 if r.top_fault else ("no verdict" if r.no_verdict else "healthy"))
        cls = worst.level.name.lower() if worst else "normal"
        message = worst.message if worst else "no level"
        body.append(f"<tr class='{cls}'><td>{when}</td><td>{60 * r.shaft_hz:.0f}</td>"
                    f"<td>{r.velocity_rms_mm_s:.3f}</td><td>{escape(r.zone)}</td>"
                    f"<td>{r.displacement_pp_um:.2f}</td><td>{escape(fault)}</td>"
                    f"<td>{cls}</td><td>{escape(message)}</td></tr>")
    lim = limits.as_dict()
    html = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>rotorcm trend: {escape(machine)}</title><style>{_CSS}</style></head><body>"
        f"<h1>Trend of machine {escape(machine)}</h1>"
        f"<p>rotorcm {escape(__version__)}; store {escape(str(db))}; {len(rows)} windows. "
        f"ISO 20816 zones of {escape(str(lim['machine_group']))}, "
        f"{escape(str(lim['foundation']))} foundation: A/B {lim['ab_mm_s']}, B/C "
        f"{lim['bc_mm_s']}, C/D {lim['cd_mm_s']} mm/s ({escape(str(lim['source']))}). "
        f"Alarms: alert at B/C, danger at C/D, the learned baseline (mean + "
        f"{config.baseline_sigma:g} sigma of {config.baseline_windows} healthy windows, "
        f"danger +{config.baseline_danger_db:g} dB; displacement p-p and acceleration RMS "
        f"against their own baselines), persistence {config.persistence} "
        f"windows, hysteresis {100 * config.hysteresis:g} %.</p>"
        "<img src='trend.png' alt='velocity RMS against time with zones and alarm limits'>"
        "<h2>Windows</h2><table><tr><th>time (UTC)</th><th>speed (rpm)</th>"
        "<th>velocity RMS (mm/s)</th><th>zone</th><th>displacement p-p (um)</th>"
        "<th>top hypothesis</th><th>alarm</th><th>explanation</th></tr>"
        f"{''.join(body)}</table></body></html>")
    path = out / "trend.html"
    path.write_text(html, encoding="utf-8")
    return path


def link_trend_page(report_html: Path) -> None:
    """Add a link to ``trend.html`` at the top of a bag report written beside it."""
    text = report_html.read_text(encoding="utf-8")
    link = "<p><a href='trend.html'>Trend page of the machine</a></p>"
    if link not in text:
        report_html.write_text(text.replace("</h1>", f"</h1>{link}", 1), encoding="utf-8")
