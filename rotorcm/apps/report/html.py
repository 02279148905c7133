"""Self-contained HTML page of a report: figures, diagnosis, peaks, parameters, notes.

One file with inline CSS and no scripts; the figures are the PNG files beside it
(relative links) or, with ``embed=True``, base64 data URIs inside it. Every text coming from
the bag is escaped.
"""

from __future__ import annotations

import base64
import datetime as _dt
import json
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING

from rotorcm import __version__
from rotorcm.apps.report.data import BagData
from rotorcm.apps.report.palette import fault_colour
from rotorcm.bag.keys import IMPORT_KEY, SIM_PARAMS_KEY

if TYPE_CHECKING:
    from rotorcm.apps.report.bifurcation import BifurcationData
    from rotorcm.apps.report.build import Report

__all__ = ["render_html", "write_bifurcation_html", "write_html"]

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0 auto;
max-width:1100px;padding:1em 2em;color:#1b1b1b;line-height:1.45}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #ccc;
padding-bottom:.2em;margin-top:1.6em}h3{font-size:1.05em;margin-bottom:.3em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
th,td{border:1px solid #d0d0d0;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #e0e0e0}
figcaption{font-size:.88em;color:#444}.missing{background:#fff6e5;border-left:4px solid
#E69F00;padding:.5em 1em}.swatch{display:inline-block;width:.9em;height:.9em;
margin-right:.4em;vertical-align:-.1em;border-radius:2px}.muted{color:#666}
.healthy{color:#006b3c;font-weight:600}.fault{color:#a33b00;font-weight:600}
"""


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (dict, list)):
        return json.dumps(v)
    return str(v)


def _kv_table(d: dict[str, object]) -> str:
    rows = "".join(f"<tr><th>{escape(str(k))}</th><td>{escape(_fmt(v))}</td></tr>"
                   for k, v in d.items())
    return f"<table>{rows}</table>"


def _img_src(out: Path, name: str, embed: bool) -> str:
    if not embed:
        return escape(name)
    data = base64.b64encode((out / name).read_bytes()).decode("ascii")
    return f"data:image/png;base64,{data}"


def _diagnosis(report: Report) -> str:
    d = report.diagnosis
    if d is None:
        return "<p class='missing'>No diagnosis: the analyzer could not process this record " \
               "(see Notes).</p>"
    faults = d.get("faults") or []
    head = ("<p class='healthy'>No fault hypothesis above the reporting threshold "
            "(healthy).</p>" if not faults else
            f"<p class='fault'>{len(faults)} fault hypothesis(es), most likely first.</p>")
    if not faults:
        return head
    fitted = any(k in h for h in faults for k in ("size", "fit_skipped",  # type: ignore[union-attr]
                                                    "balance_quality"))
    rows = []
    for h in faults:  # type: ignore[union-attr]
        t = str(h["type"])
        extra = f" (wave order N = {h['wave_order']})" if "wave_order" in h else ""
        size = f"<td>{escape(_fit_cell(h))}</td>" if fitted else ""
        rows.append(f"<tr><td><span class='swatch' style='background:{fault_colour(t)}'>"
                    f"</span>{escape(t.replace('_', ' '))}{escape(extra)}</td>"
                    f"<td class='num'>{float(h['confidence']):.2f}</td>"
                    f"<td class='num'>{float(h['severity']):.2f}</td>{size}"
                    f"<td>{escape(str(h['evidence']))}</td></tr>")
    size_head = "<th>size (model fit, 90 % interval)</th>" if fitted else ""
    # what the confidences are (calibrated, or the rule scores and why; issue 15 item 5)
    basis = (f"<p>confidence: {escape(str(d['confidence_basis']))}</p>"
             if d.get("confidence_basis") else "")
    return (head + "<table><tr><th>fault type</th><th>confidence (0–1)</th>"
            f"<th>severity (0–1)</th>{size_head}<th>evidence</th></tr>" + "".join(rows)
            + "</table>" + basis)


def _fit_cell(h: dict[str, object]) -> str:
    """Size of a fitted fault (``size_text``, misfit), why it was not fitted, and the
    ISO 21940-11 balance quality of an unbalance."""
    parts = []
    if "size_text" in h:
        parts.append(f"{h['size_text']}, misfit {float(h['misfit']):.2f}")  # type: ignore[arg-type]
    elif "size" in h:
        size = h["size"]
        assert isinstance(size, dict)
        parts.append(f"{size['parameter']} = {float(size['value']):.3g} {size['unit']} "
                     f"[{float(size['low']):.3g}, {float(size['high']):.3g}]")
    elif "fit_skipped" in h:
        parts.append(f"not fitted: {h['fit_skipped']}")
    q = h.get("balance_quality")
    if isinstance(q, dict):
        parts.append(f"ISO 21940-11 balance quality: e·Ω = {float(q['g_mm_s']):.3g} mm/s, "
                     f"meets {q['grade']} ({q['source']})")
    return "; ".join(parts) or "—"


def _peaks(report: Report) -> str:
    if not report.peaks:
        return "<p class='muted'>No peaks (no diagnosis).</p>"
    rows = []
    for p in report.peaks:
        snr = "" if p["snr_db"] is None else f"{p['snr_db']:.1f}"
        rows.append(f"<tr><td>{escape(str(p['spectrum']))}</td><td>{escape(str(p['channel']))}"
                    f"</td><td class='num'>{float(p['freq_hz']):.3f}</td>"  # type: ignore[arg-type]
                    f"<td class='num'>{float(p['order']):.4f}</td>"  # type: ignore[arg-type]
                    f"<td class='num'>{float(p['amplitude']):.4g}</td>"  # type: ignore[arg-type]
                    f"<td>{escape(str(p['unit']))}</td><td class='num'>{snr}</td>"
                    f"<td>{escape(str(p['label']) or '—')}</td></tr>")
    return ("<table><tr><th>spectrum</th><th>channel</th><th>frequency (Hz)</th>"
            "<th>order (–)</th><th>amplitude</th><th>unit</th><th>SNR (dB)</th>"
            "<th>label</th></tr>" + "".join(rows) + "</table>"
            "<p class='muted'>Envelope amplitudes are relative to the mean squared envelope; "
            "“—” = no kinematic line within tolerance.</p>")


def _figures(report: Report, embed: bool) -> str:
    out = report.html.parent
    parts = []
    for f in report.figures:
        if f.file is not None:
            parts.append(f"<figure id='{escape(f.key)}'><h3>{escape(f.title)}</h3>"
                         f"<img src='{_img_src(out, f.file, embed)}' alt='{escape(f.title)}'>"
                         f"<figcaption>{escape(f.caption)}</figcaption></figure>")
        else:
            parts.append(f"<figure id='{escape(f.key)}'><h3>{escape(f.title)}</h3>"
                         f"<p class='missing'>Not drawn: {escape(str(f.reason))}.</p></figure>")
    return "".join(parts)


def _parameters(data: BagData) -> str:
    parts = []
    if data.sim_params is not None:
        parts.append(f"<h3>Simulation parameters (<code>{SIM_PARAMS_KEY}</code>)</h3>"
                     + _kv_table(dict(sorted(data.sim_params.items()))))
    if data.import_meta is not None:
        parts.append(f"<h3>Import metadata (<code>{IMPORT_KEY}</code>)</h3>"
                     + _kv_table(data.import_meta))
    others = {k: v for k, v in data.custom_data.items() if k not in (SIM_PARAMS_KEY, IMPORT_KEY)}
    if others:
        parts.append("<h3>Other custom data</h3>" + _kv_table(dict(others)))
    if not parts:
        parts.append("<p class='muted'>The bag stores no parameters or import metadata.</p>")
    topics = "".join(f"<tr><td>{escape(n)}</td><td>{escape(t)}</td><td class='num'>{c}</td>"
                     f"</tr>" for n, (t, c) in sorted(data.topics.items()))
    parts.append("<h3>Topics</h3><table><tr><th>topic</th><th>type</th><th>messages</th></tr>"
                 f"{topics}</table>")
    return "".join(parts)


def render_html(report: Report, data: BagData, *, embed: bool = False) -> str:
    """The report page as a string (see :func:`write_html`)."""
    s = report.summary
    summary = {
        "bag": s["bag"], "record": f"{s['topic']} ({s['quantity']}, {s['unit']})",
        "channels": ", ".join(s["channels"]),  # type: ignore[arg-type]
        "analysed channel": s["channel"],
        "probe pair": s["probe"] or "none (no x–y pair in the record)",
        "sample rate (Hz)": s["sample_rate_hz"], "duration (s)": s["duration_s"],
        "shaft speed": f"{s['shaft_hz']:.4f} Hz = {s['shaft_rpm']:.1f} rev/min "
                       f"(from {s['shaft_hz_source']})",
        "keyphasor instants": s["keyphasor_count"], "bearing": s["bearing"],
        "kinematic frequencies (Hz)": ", ".join(f"{k} {v:.3f}" for k, v in
                                                s["frequencies_hz"].items()),  # type: ignore[union-attr]
        "motion (Poincaré)": s["motion"] or "unknown",
    }
    notes = "".join(f"<li>{escape(n)}</li>" for n in report.notes) or "<li>none</li>"
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>rotorcm report: {escape(data.path.name)}</title><style>{_CSS}</style></head>"
        f"<body><h1>Vibration report: {escape(data.path.name)}</h1>"
        f"<p class='muted'>rotorcm {escape(__version__)}, generated {stamp}</p>"
        f"<h2>Summary</h2>{_kv_table(summary)}"
        f"<h2>Diagnosis</h2>{_diagnosis(report)}"
        f"<h2>Figures</h2>{_figures(report, embed)}"
        f"<h2>Peaks</h2>{_peaks(report)}"
        f"<h2>Parameters and metadata</h2>{_parameters(data)}"
        f"<h2>Notes</h2><ul>{notes}</ul></body></html>")


def write_html(report: Report, data: BagData, *, embed: bool = False) -> Path:
    """Write ``report.html`` (UTF-8); returns its path."""
    report.html.write_text(render_html(report, data, embed=embed), encoding="utf-8")
    return report.html


def write_bifurcation_html(path: Path, data: BifurcationData, *, source: Path, png: str) -> Path:
    """``report.html`` of a sweep: the bifurcation diagram and a table of its cases."""
    import numpy as np

    rows = []
    for lab in data.case_labels:
        sel = data.cases == lab
        v = data.values[sel]
        ok = np.isfinite(data.samples[sel])
        rows.append(f"<tr><td>{escape(lab or 'all')}</td><td class='num'>"
                    f"{np.unique(v).size}</td><td class='num'>{int(ok.sum())}</td>"
                    f"<td class='num'>{np.nanmin(v):.6g} … {np.nanmax(v):.6g}</td></tr>")
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    text = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>rotorcm bifurcation: {escape(source.name)}</title><style>{_CSS}</style>"
        f"</head><body><h1>Bifurcation diagram: {escape(source.name)}</h1>"
        f"<p class='muted'>rotorcm {escape(__version__)}, generated {stamp}; data "
        f"{escape(str(source))}</p><figure><img src='{escape(png)}' alt='bifurcation diagram'>"
        f"<figcaption>Poincaré samples of {escape(data.coordinate)} at every value of "
        f"{escape(data.parameter)}: one dot per section instant. One dot per value = "
        "period-1; k dots = period-k; a vertical smear = quasi-periodic or chaotic "
        "motion.</figcaption></figure><h2>Cases</h2><table><tr><th>case</th>"
        "<th>parameter values</th><th>points</th><th>range (SI)</th></tr>"
        + "".join(rows) + "</table></body></html>")
    path.write_text(text, encoding="utf-8")
    return path
