"""Build a report for one bag: load, diagnose, draw every figure, write the HTML.

The analysis itself is the analyzer's (:func:`fault_analyzer_node.analysis.analyze` and the
spectrum / envelope / Poincaré functions it uses); this module only chooses what to show.
A figure that cannot be drawn from the data (an orbit from one accelerometer, a Poincaré
section without a keyphasor) is not drawn: the report states why.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from fault_analyzer_node.analysis import AnalyzerConfig, Diagnosis, analyze
from fault_analyzer_node.envelope import squared_envelope_spectrum
from fault_analyzer_node.families import Line, kinematic_lines, waviness_lines
from fault_analyzer_node.offline import default_segment_s, rotor_from_custom_data
from fault_analyzer_node.poincare import poincare_section
from fault_analyzer_node.spectra import Spectrum, amplitude_spectrum, full_spectrum
from rotorcm.apps.report import fitfigs, specfigs, timefigs
from rotorcm.apps.report._mpl import save_png
from rotorcm.apps.report.data import BagData, Record, bearing_overrides, load_bag
from rotorcm.apps.report.html import write_html
from rotorcm.apps.report.specfigs import Peak
from rotorcm.apps.report.units import derivative_unit
from rotorcm.bag.keys import MODEL_KEY, SIM_PARAMS_KEY
from rotorcm.bearings import BearingGeometry, available_presets, load_preset
from rotorcm.errors import ParameterError, RotorcmError, SignalError
from rotorcm.signals import SENSOR_QUANTITIES, Quantity, VibrationBlock
from rotorcm.validation import check_int, check_range

__all__ = ["FigureEntry", "Probe", "Report", "ReportOptions", "make_report"]

_N_HARMONICS = 4


class Probe(Enum):
    """Measurement plane pair of the simulated rotor (channels ``<probe>_x``, ``<probe>_y``)."""

    DISC = "disc"
    JOURNAL_L = "journal_l"
    JOURNAL_R = "journal_r"


@dataclass(frozen=True, slots=True)
class ReportOptions:
    """Choices of ``rotorcm report`` (validated).

    Attributes
    ----------
    probe : Probe or None
        x–y pair for the seed figures (channels ``<probe>_x/_y``); None = ``disc`` when
        present, else the first ``<name>_x/<name>_y`` pair (``rotor`` of the gas model).
    channel : str or None
        Channel analysed and shown alone (default ``<probe>_x`` or the first channel).
    bearing : str or None
        Bearing preset overriding the bag's.
    rpm : float or None
        Shaft speed (rev/min) overriding the bag's.
    embed : bool
        Embed the PNGs in the HTML (base64) instead of linking the files beside it.
    history_revs : int
        Shaft revolutions shown in the time history and the orbit.
    fit : bool
        Size the top hypotheses by fitting the simulator (:mod:`rotorcm.apps.fit`) and draw,
        for each, the measured and the best-fit simulated spectra overlaid.
    machine_file : str or None
        Machine file of ``rotorcm calibrate`` for ``fit`` (default: the bag's own simulator
        parameters).
    """

    probe: Probe | None = None
    channel: str | None = None
    bearing: str | None = None
    rpm: float | None = None
    embed: bool = False
    history_revs: int = 10
    fit: bool = False
    machine_file: str | None = None

    def __post_init__(self) -> None:
        if self.probe is not None and not isinstance(self.probe, Probe):
            raise ParameterError("probe", self.probe, ", ".join(p.value for p in Probe))
        if self.bearing is not None:  # a preset, catalogue designation or TOML file
            from rotorcm.bearing_catalog import resolve_bearing

            resolve_bearing(self.bearing)
        if self.rpm is not None:
            check_range("rpm", self.rpm, 0.0, 1e6, lo_open=True)
        check_int("history_revs", self.history_revs, 1, 10_000)
        if self.machine_file is not None and not self.fit:
            raise ParameterError("machine_file", self.machine_file, "only with fit=True")


@dataclass(frozen=True, slots=True)
class FigureEntry:
    """One report figure: drawn (``file``) or not (``reason``)."""

    key: str
    title: str
    caption: str
    file: str | None = None
    reason: str | None = None


@dataclass(frozen=True, slots=True)
class Report:
    """What :func:`make_report` wrote.

    Attributes
    ----------
    html : Path
        The HTML file.
    figures : list of FigureEntry
        Every figure, drawn or not.
    summary : dict
        Shaft speed, VC frequency, motion, channel, bearing, quantity (SI).
    diagnosis : dict or None
        JSON contract of the analyzer (None if the analysis failed; see ``notes``).
    peaks : list of dict
        Peak table rows: ``freq_hz, order, amplitude, unit, snr_db, label, spectrum``.
    notes : list of str
        What was dropped, assumed or could not be done.
    """

    html: Path
    figures: list[FigureEntry]
    summary: dict[str, Any]
    diagnosis: dict[str, Any] | None
    peaks: list[dict[str, object]]
    notes: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, object]:
        """JSON form (``report.json``)."""
        return {"html": self.html.name, "summary": self.summary, "diagnosis": self.diagnosis,
                "peaks": self.peaks, "notes": self.notes,
                "figures": [{"key": f.key, "title": f.title, "file": f.file,
                             "reason": f.reason} for f in self.figures]}


# --------------------------------------------------------------------------- context
@dataclass
class _Context:
    data: BagData
    record: Record
    bearing: BearingGeometry
    shaft_hz: float
    shaft_hz_source: str
    channel: str
    probe_name: str
    probe_xy: tuple[str, str] | None
    keyphasor_s: np.ndarray | None
    notes: list[str]
    options: ReportOptions

    @property
    def block(self) -> VibrationBlock:
        return self.record.block

    @property
    def fs(self) -> float:
        return self.block.sample_rate_hz


def _bearing(data: BagData, options: ReportOptions, notes: list[str]) -> BearingGeometry:
    from rotorcm.bearing_catalog import geometry_from_metadata, load_bearing

    if options.bearing is not None:
        return load_bearing(options.bearing)
    if data.sim_params is not None:
        preset = str(data.sim_params.get("preset", "jis6306"))
        try:
            return load_preset(preset, **bearing_overrides(data.sim_params))
        except RotorcmError as exc:
            fallback = preset if preset in available_presets() else "jis6306"
            notes.append(f"bearing of the simulation parameters not usable ({exc}); "
                         f"preset {fallback} used")
            return load_preset(fallback)
    if data.import_meta is not None and "bearing" in data.import_meta:
        name = str(data.import_meta["bearing"])
        try:
            stored = geometry_from_metadata(data.import_meta)
        except RotorcmError as exc:
            stored = None
            notes.append(f"import metadata bearing {name!r} not usable ({exc})")
        if stored is not None:
            return stored
        notes.append(f"import metadata names bearing {name!r}, which is no preset; "
                     "jis6306 assumed (use --bearing)")
        return load_preset("jis6306")
    notes.append("the bag names no bearing; preset jis6306 assumed (use --bearing)")
    return load_preset("jis6306")


def _shaft_speed(data: BagData, options: ReportOptions,
                 kp: np.ndarray | None) -> tuple[float, str]:
    if options.rpm is not None:
        return options.rpm / 60.0, "--rpm"
    if kp is not None and kp.size >= 3:
        return float(1.0 / np.median(np.diff(kp))), "keyphasor"
    if data.shaft is not None and data.shaft.shaft_speed_hz > 0:
        return float(data.shaft.shaft_speed_hz), "shaft/reference speed"
    if data.import_meta is not None and "rpm" in data.import_meta:
        return float(data.import_meta["rpm"]) / 60.0, "import metadata rpm"  # type: ignore[arg-type]
    msg = f"{data.path}: no shaft speed in the bag (no keyphasor, speed or import rpm); pass --rpm"
    raise SignalError(msg)


def _context(data: BagData, options: ReportOptions) -> _Context:
    notes = list(data.notes)
    rec = data.main
    names = rec.block.channel_names
    if not names or rec.block.n_samples == 0:
        msg = f"{data.path}: {rec.topic} holds no channels or no samples; nothing to report"
        raise SignalError(msg)
    if options.channel is not None and options.channel not in names:
        msg = (f"no channel {options.channel!r} in {rec.topic}; channels are "
               f"{', '.join(names)}")
        raise SignalError(msg)
    if options.probe is not None:
        probe = options.probe.value
    else:
        pairs = [n[:-2] for n in names if n.endswith("_x") and f"{n[:-2]}_y" in names]
        probe = "disc" if "disc" in pairs or not pairs else pairs[0]
    px, py = f"{probe}_x", f"{probe}_y"
    probe_xy = (px, py) if px in names and py in names else None
    channel = options.channel or (px if probe_xy else names[0])
    if data.custom_data.get(MODEL_KEY) == "gas_journal":
        notes.append("gas journal bearing model: the rolling-bearing lines (VC, BPFO, BPFI, "
                     "BSF, FTF) of the report's bearing preset do not apply to it; read the "
                     "shaft harmonics, subharmonics and the Poincaré section")
    kp = None
    if data.shaft is not None and data.shaft.keyphasor_ns.size >= 2:
        k = (data.shaft.keyphasor_ns - rec.block.stamp_ns).astype(np.float64) * 1e-9
        k = k[(k >= 0.0) & (k <= rec.block.duration_s)]
        kp = k if k.size >= 2 else None
    shaft_hz, source = _shaft_speed(data, options, kp)
    return _Context(data=data, record=rec, bearing=_bearing(data, options, notes),
                    shaft_hz=shaft_hz, shaft_hz_source=source, channel=channel,
                    probe_name=probe, probe_xy=probe_xy, keyphasor_s=kp, notes=notes,
                    options=options)


# ------------------------------------------------------------------------- analysis
def _blocks(ctx: _Context) -> list[VibrationBlock]:
    """Every quantity of the bag, fused as ``rotorcm analyze`` does (the main record first)."""
    return [ctx.block] + [r.block for q, r in sorted(ctx.data.records.items())
                          if r is not ctx.record and q in SENSOR_QUANTITIES]


def _diagnose(ctx: _Context) -> Diagnosis | None:
    # the Welch segment rule of ``rotorcm analyze`` (75 turns, >= 1 s, <= half the record),
    # so the report's diagnosis is the one ``rotorcm analyze --json`` prints
    rpm_hz = ctx.shaft_hz if ctx.shaft_hz_source == "--rpm" else None
    window = min(default_segment_s(ctx.record.block.duration_s, ctx.record.shaft, rpm_hz),
                 ctx.block.duration_s)
    try:
        rotor = rotor_from_custom_data({MODEL_KEY: ctx.data.custom_data.get(
            MODEL_KEY, "ball_bearing"), SIM_PARAMS_KEY: ctx.data.sim_params})
        cfg = AnalyzerConfig(window_s=window, n_harmonics=_N_HARMONICS, rotor=rotor)
        shaft = ctx.record.shaft
        usable = shaft is not None and (shaft.keyphasor_ns.size >= 2 or shaft.shaft_speed_hz > 0)
        blocks = _blocks(ctx)
        diag = analyze(blocks if len(blocks) > 1 else ctx.block, bearing=ctx.bearing,
                       shaft=shaft,
                       shaft_hz=rpm_hz if usable else ctx.shaft_hz, config=cfg,
                       channel=ctx.channel)
    except RotorcmError as exc:
        ctx.notes.append(f"the analyzer could not diagnose this record: {exc}")
        return None
    if not diag.has_verdict:  # sensor fault or too short: no "healthy" in the report
        ctx.notes.append(f"the analyzer gives no fault verdict: {diag.no_verdict}")
        return None
    return diag


def _fmax(ctx: _Context) -> float:
    fr = ctx.bearing.frequencies(ctx.shaft_hz)
    return float(min(ctx.fs / 2, 1.1 * max(4 * fr.vc_hz, 2 * fr.bpfi_hz, 10 * ctx.shaft_hz)))


def _env_fmax(ctx: _Context) -> float:
    fr = ctx.bearing.frequencies(ctx.shaft_hz)
    return float(min(ctx.fs / 4, (_N_HARMONICS + 0.6) * max(fr.bpfi_hz, 2 * fr.bsf_hz)))


def _wave_orders(ctx: _Context, diag: Diagnosis | None) -> list[int]:
    orders: list[int] = []
    sp = ctx.data.sim_params or {}
    if float(sp.get("inner_waviness_pmax_m", 0.0) or 0.0) > 0:  # type: ignore[arg-type]
        orders.append(int(sp.get("inner_waviness_order", 0)))  # type: ignore[call-overload]
    if diag is not None:
        orders += [h.wave_order for h in diag.faults if h.wave_order]
    return sorted({o for o in orders if o > 0})


def _lines(ctx: _Context, diag: Diagnosis | None, fmax: float) -> list[Line]:
    lines = list(kinematic_lines(ctx.shaft_hz, ctx.bearing, fmax_hz=fmax,
                                 n_harmonics=_N_HARMONICS))
    for n in _wave_orders(ctx, diag):
        lines += list(waviness_lines(ctx.shaft_hz, ctx.bearing, n, fmax_hz=fmax))
    return lines


def _peaks(diag: Diagnosis | None, spectrum: str, channel: str) -> list[Peak]:
    if diag is None:
        return []
    return [Peak(float(p["freq_hz"]), float(p["amplitude"]), str(p["label"]))  # type: ignore[arg-type]
            for p in diag.peaks if p.get("spectrum") == spectrum and p.get("channel") == channel]


def _peak_table(ctx: _Context, diag: Diagnosis | None) -> list[dict[str, object]]:
    if diag is None:
        return []
    rows = []
    for p in diag.peaks:
        env = p.get("spectrum") == "envelope"
        f = float(p["freq_hz"])  # type: ignore[arg-type]
        snr = float(p.get("snr", float("nan")))  # type: ignore[arg-type]
        rows.append({"freq_hz": round(f, 3), "order": round(f / ctx.shaft_hz, 4),
                     "amplitude": float(p["amplitude"]),  # type: ignore[arg-type]
                     "unit": "–" if env else ctx.block.unit,
                     "snr_db": round(20 * np.log10(snr), 1) if snr > 0 else None,
                     "label": p["label"], "spectrum": p.get("spectrum", "amplitude"),
                     "channel": p.get("channel", ctx.channel)})
    return rows


# -------------------------------------------------------------------------- figures
class _NotDrawn(Exception):
    """A figure the data cannot support; the message is the reason shown in the report."""


def _xy_problem(ctx: _Context) -> str | None:
    """Why the record has no x–y displacement pair of the probe (None if it has one)."""
    q = ctx.block.quantity
    names = ", ".join(ctx.block.channel_names)
    if q is not Quantity.DISPLACEMENT:
        n = len(ctx.block.channel_names)
        return (f"this record holds {n} {q.name.lower()} channel(s) ({names}, "
                f"{ctx.block.unit}), no shaft displacement")
    if ctx.probe_xy is None:
        p = ctx.probe_name
        return f"this record has no {p}_x/{p}_y pair (channels: {names})"
    return None


def _xy(ctx: _Context, what: str) -> tuple[np.ndarray, np.ndarray]:
    problem = _xy_problem(ctx)
    if problem is not None:
        msg = f"{what} needs an x–y pair of shaft displacement probes; {problem}"
        raise _NotDrawn(msg)
    return ctx.block.channel(ctx.probe_xy[0]), ctx.block.channel(ctx.probe_xy[1])  # type: ignore[index]


def _tail(ctx: _Context) -> slice:
    n = ctx.block.n_samples
    k = min(n, max(64, round(ctx.options.history_revs * ctx.fs / ctx.shaft_hz)))
    return slice(n - k, n)


def _fig_time(ctx: _Context) -> Figure:
    sl = _tail(ctx)
    names = list(ctx.probe_xy) if ctx.probe_xy else [ctx.channel]
    t0 = sl.start / ctx.fs
    t = np.arange(sl.stop - sl.start) / ctx.fs
    kp = None if ctx.keyphasor_s is None else ctx.keyphasor_s - t0
    return timefigs.time_history_figure(
        t, [(n, ctx.block.channel(n)[sl]) for n in names], unit=ctx.block.unit,
        title=f"(a) Time history, last {t[-1] * 1e3:.0f} ms "
              f"({(sl.stop - sl.start) * ctx.shaft_hz / ctx.fs:.1f} revolutions)",
        keyphasor_s=kp)


def _fig_orbit(ctx: _Context) -> Figure:
    x, y = _xy(ctx, "an orbit")
    sl = _tail(ctx)
    marks = None
    if ctx.keyphasor_s is not None:
        sec = poincare_section(np.vstack([x, y]), ctx.fs, keyphasor_s=ctx.keyphasor_s)
        inside = sec.times_s >= sl.start / ctx.fs
        marks = (sec.points[inside, 0], sec.points[inside, 1])
    return timefigs.orbit_figure(x[sl], y[sl], unit=ctx.block.unit, marks=marks,
                                 title=f"(c) Orbit of the {ctx.probe_name} centre, "
                                       f"last {ctx.options.history_revs} revolutions")


def _fig_poincare(ctx: _Context, diag: Diagnosis | None) -> Figure:
    if ctx.keyphasor_s is None or ctx.keyphasor_s.size < 8:
        n = 0 if ctx.keyphasor_s is None else ctx.keyphasor_s.size
        msg = (f"a once-per-turn section needs keyphasor instants; the bag has {n} (a speed "
               f"of {60 * ctx.shaft_hz:.1f} rev/min from the {ctx.shaft_hz_source} cannot "
               "hold the shaft phase over the record)")
        problem = _xy_problem(ctx)
        if problem is not None:
            msg += f", and {problem}"
        raise _NotDrawn(msg)
    x, y = _xy(ctx, "a Poincaré section of the shaft centre")
    sec = poincare_section(np.vstack([x, y]), ctx.fs, keyphasor_s=ctx.keyphasor_s)
    return timefigs.poincare_figure(
        sec.points[:, 0], sec.points[:, 1], xlabel=f"{ctx.probe_xy[0]}",  # type: ignore[index]
        ylabel=f"{ctx.probe_xy[1]}", x_unit=ctx.block.unit,  # type: ignore[index]
        y_unit=ctx.block.unit, motion=None if diag is None else diag.motion.label,
        title="(d) Poincaré section, once per shaft turn (keyphasor)")


def _velocity(ctx: _Context, name: str, q: np.ndarray) -> tuple[np.ndarray, str]:
    vel = ctx.data.records.get(Quantity.VELOCITY)
    if vel is not None and name in vel.block.channel_names:
        off = ctx.block.first_sample_index - vel.block.first_sample_index
        v = vel.block.channel(name)
        if (vel.block.sample_rate_hz == ctx.fs and off >= 0
                and v.size - off >= ctx.block.n_samples):
            return v[off: off + ctx.block.n_samples], f"from topic {vel.topic}"
    return np.gradient(q, 1.0 / ctx.fs), "differentiated from displacement"


def _fig_phase(ctx: _Context) -> Figure:
    x, y = _xy(ctx, "a phase portrait")
    sl = _tail(ctx)
    pairs, source = [], ""
    for name, q in zip(ctx.probe_xy or (), (x, y), strict=True):
        v, source = _velocity(ctx, name, q)
        pairs.append((name, q[sl], v[sl]))
    return timefigs.phase_portrait_figure(pairs, unit=ctx.block.unit,
                                          velocity_unit=derivative_unit(ctx.block.unit),
                                          title="Phase portraits", velocity_source=source)


def _channel_spectrum(ctx: _Context, diag: Diagnosis | None) -> tuple[Spectrum, int]:
    ci = ctx.block.channel_names.index(ctx.channel)
    if diag is not None and "amplitude" in diag.spectra:
        return diag.spectra["amplitude"], ci
    nps = min(ctx.block.n_samples, round(min(ctx.block.duration_s,
                                             max(1.0, 100.0 / ctx.shaft_hz)) * ctx.fs))
    return amplitude_spectrum(ctx.block.samples, ctx.fs, nperseg=nps), ci


def _fig_spectrum(ctx: _Context, diag: Diagnosis | None, lines: list[Line]) -> Figure:
    spec, row = _channel_spectrum(ctx, diag)
    return specfigs.amplitude_spectrum_figure(
        spec, row=row, unit=ctx.block.unit, fmax_hz=_fmax(ctx), shaft_hz=ctx.shaft_hz,
        peaks=_peaks(diag, "amplitude", ctx.channel), lines=lines,
        title=f"(b) Amplitude spectrum of {ctx.channel} (resolution {spec.resolution:.3g} Hz)")


def _fig_log(ctx: _Context, diag: Diagnosis | None, lines: list[Line]) -> Figure:
    spec, row = _channel_spectrum(ctx, diag)
    return specfigs.log_spectrum_figure(
        spec, row=row, unit=ctx.block.unit, fmax_hz=_fmax(ctx), shaft_hz=ctx.shaft_hz,
        lines=lines, peaks=_peaks(diag, "amplitude", ctx.channel),
        title=f"Log spectrum of {ctx.channel} with kinematic lines "
              f"(f_s = {ctx.shaft_hz:.3f} Hz, bearing {ctx.bearing.name})")


def _fig_envelope(ctx: _Context, diag: Diagnosis | None) -> Figure:
    ses = None if diag is None else diag.spectra.get("envelope_raw")
    peaks = _peaks(diag, "envelope", ctx.channel)
    if ses is None:
        x = ctx.block.channel(ctx.channel)
        ses = squared_envelope_spectrum(x[: int(min(x.size, 10.0 * ctx.fs))], ctx.fs)
        peaks = []
    return specfigs.envelope_figure(ses, shaft_hz=ctx.shaft_hz, bearing=ctx.bearing,
                                    fmax_hz=_env_fmax(ctx), n_harmonics=_N_HARMONICS,
                                    band_hz=(0.0, ctx.fs / 2), peaks=peaks,
                                    title=f"Squared envelope spectrum of {ctx.channel}")


def _fig_full(ctx: _Context) -> Figure:
    x, y = _xy(ctx, "a full spectrum")
    nps = min(x.size, round(min(ctx.block.duration_s, max(1.0, 100.0 / ctx.shaft_hz)) * ctx.fs))
    spec = full_spectrum(x, y, ctx.fs, nperseg=nps)
    return specfigs.full_spectrum_figure(spec, unit=ctx.block.unit, fmax_hz=_fmax(ctx),
                                         shaft_hz=ctx.shaft_hz,
                                         title=f"Full spectrum of {ctx.probe_xy[0]} + i "  # type: ignore[index]
                                               f"{ctx.probe_xy[1]}")  # type: ignore[index]


def _fig_waterfall(ctx: _Context) -> Figure:
    x = ctx.block.channel(ctx.channel)
    if x.size * ctx.shaft_hz / ctx.fs < 24:
        msg = "a cascade needs at least 24 shaft revolutions (2 per segment)"
        raise _NotDrawn(msg)
    n_seg = int(min(12, x.size * ctx.shaft_hz / ctx.fs // 2))
    data = specfigs.cascade(x, ctx.fs, n_segments=n_seg, keyphasor_s=ctx.keyphasor_s,
                            shaft_hz=ctx.shaft_hz)
    return specfigs.waterfall_figure(data, unit=ctx.block.unit, fmax_hz=_fmax(ctx),
                                     shaft_hz=ctx.shaft_hz,
                                     title=f"Waterfall of {ctx.channel}")


_CAPTIONS = {
    "time_history": "Samples of the probe pair (or the analysed channel) over the last "
                    "revolutions; ticks mark the keyphasor instants when the bag has them.",
    "spectrum": "Hann-windowed Welch amplitude spectrum; the strongest labelled peaks are "
                "marked (labels from the kinematic line families).",
    "orbit": "Shaft-centre path in the probe plane (x horizontal, y vertical up); dots at "
             "the keyphasor instants (when the bag has them).",
    "poincare": "Probe position sampled once per shaft turn at the keyphasor instants "
                "(cubic interpolation between samples).",
    "phase_portraits": "Velocity against displacement for each probe direction.",
    "log_spectrum": "Dashed ticks: every kinematic line of the families in the legend "
                    "(long ticks = fundamentals); triangles and text: detected peaks with "
                    "their labels.",
    "envelope": "Spectrum of the squared envelope of the whole band (the analyzer's raw "
                "view; triangles: its labelled envelope peaks); dashed lines at BPFO, BPFI, "
                "2BSF, FTF and their harmonics. Localized defects are read from acceleration; "
                "for displacement records the view is shown for completeness.",
    "full_spectrum": "Spectrum of x + i·y: forward whirl at positive, backward whirl at "
                     "negative frequency.",
    "waterfall": "Amplitude spectra of consecutive segments, stacked over time (over speed "
                 "for a run-up).",
}


def _draw(key: str, title: str, out: Path, fn: object, caption: str | None = None
          ) -> FigureEntry:
    caption = _CAPTIONS[key] if caption is None else caption
    try:
        fig = fn()  # type: ignore[operator]
    except _NotDrawn as exc:
        return FigureEntry(key, title, caption, reason=str(exc))
    except RotorcmError as exc:
        return FigureEntry(key, title, caption, reason=f"could not be computed: {exc}")
    name = f"{key}.png"
    save_png(fig, out / name)
    return FigureEntry(key, title, caption, file=name)


# ------------------------------------------------------------------------------ fit
FIT_TITLE = "Measured and best-fit simulated spectra"
FIT_CAPTION = ("Flat-top Welch amplitude spectra of the measured record (dark) and of the "
               "simulator run at the fitted size (brown), with the quantity, channel, sample "
               "rate and segment length the fit compared; dashed ticks and triangles: the "
               "evidence lines whose levels the fit matched. The simulation has no sensor "
               "noise: its floor below the measured one is not evidence.")


def _fit(ctx: _Context, diag: Diagnosis | None) -> tuple[list[Any], str]:
    """Size the top hypotheses of ``diag`` (:func:`rotorcm.apps.fit.fit_diagnosis`, then
    reordered by fit weight as ``rotorcm analyze --fit`` does); returns the FitOutcomes and,
    when nothing was fitted, why (no verdict, healthy, no machine model)."""
    from rotorcm.apps.calibrate import read_machine_file
    from rotorcm.apps.fit import fit_diagnosis, ranked

    if diag is None:
        return [], "the analyzer gives no fault verdict for this record (see Notes): nothing " \
                   "to fit"
    if not diag.faults:
        return [], "no fault hypothesis to fit (healthy)"
    machine = (None if ctx.options.machine_file is None
               else read_machine_file(ctx.options.machine_file))
    custom: dict[str, object] = {MODEL_KEY: ctx.data.custom_data.get(MODEL_KEY, "ball_bearing"),
                                 SIM_PARAMS_KEY: ctx.data.sim_params}
    fits, notes = fit_diagnosis(diag, _fit_blocks(ctx)[0], custom, machine=machine)
    ctx.notes.extend(notes)
    if not fits:
        return [], "; ".join(notes) or "no hypothesis was fitted"
    diag.faults[:] = ranked(diag.faults, fits)
    return fits, ""


def _fit_blocks(ctx: _Context) -> tuple[list[VibrationBlock], str]:
    """The records and the report's channel as the fit sees them: renamed by the machine
    file's ``[channels]`` map (a measured machine's names -> the simulator's)."""
    from rotorcm.apps.calibrate import apply_channel_map, read_machine_channels

    blocks = _blocks(ctx)
    if ctx.options.machine_file is None:
        return blocks, ctx.channel
    mapping = read_machine_channels(ctx.options.machine_file)
    return ([apply_channel_map(b, mapping, strict=False) for b in blocks],
            mapping.get(ctx.channel, ctx.channel))


def _fit_figures(ctx: _Context, diag: Diagnosis | None, fits: list[Any], why: str,
                 diagnosis: dict[str, Any] | None, out: Path) -> list[FigureEntry]:
    """One overlay per fitted hypothesis (the fit fields and ``size_text`` added to the
    faults of ``diagnosis``), or one entry with the reason nothing was fitted."""
    from rotorcm.apps.fit import add_fit_fields, balance_quality

    if diag is None or diagnosis is None or not fits:
        return [FigureEntry("fit", FIT_TITLE, FIT_CAPTION, reason=why)]
    faults = diagnosis["faults"]
    add_fit_fields(faults, diag, fits)
    blocks, channel = _fit_blocks(ctx)
    entries = []
    for o in fits:
        fault = o.hypothesis.type.value
        key, title = f"fit_{fault}", f"Fit of {fault.replace('_', ' ')}: {FIT_TITLE.lower()}"
        if o.size is None:
            entries.append(FigureEntry(key, title, FIT_CAPTION,
                                       reason=f"size not fitted: {o.reason}"))
            continue
        for h, item in zip(diag.faults, faults, strict=True):
            if h is o.hypothesis:
                item["size_text"] = o.size.text()
        q = balance_quality(o, diag) if o.size.parameter == "eccentricity_m" else None
        grade = None if q is None else (f"ISO 21940-11 at {60 * diag.shaft_hz:.0f} rpm: "
                                        f"e·Ω = {q['g_mm_s']:.3g} mm/s, meets {q['grade']}")

        def draw(o: Any = o, grade: str | None = grade) -> Figure:
            ov = fitfigs.overlay_data(o, blocks, channel)
            return fitfigs.fit_overlay_figure(ov, fmax_hz=_fmax(ctx), shaft_hz=ctx.shaft_hz,
                                              grade=grade)

        entries.append(_draw(key, title, out, draw, FIT_CAPTION))
    return entries


def make_report(
    bag: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    options: ReportOptions | None = None,
) -> Report:
    """Write ``<out_dir>/report.html``, the figure PNGs and ``report.json`` for one bag.

    Parameters
    ----------
    bag : str or Path
        Bag directory or ``.mcap`` file (simulated or imported).
    out_dir : str or Path
        Output directory (created; existing report files are overwritten).
    options : ReportOptions, optional

    Returns
    -------
    Report

    Raises
    ------
    BagError
        Missing, corrupt or empty bag.
    SignalError
        No shaft speed available, or an unknown ``channel``.
    ParameterError
        ``options.machine_file`` unreadable or not a machine file.
    """
    opts = options or ReportOptions()
    data = load_bag(bag)
    ctx = _context(data, opts)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    diag = _diagnose(ctx)
    fits, why = _fit(ctx, diag) if opts.fit else ([], "")
    fmax = _fmax(ctx)
    lines = _lines(ctx, diag, fmax)
    specs = [
        ("time_history", "(a) Time history", lambda: _fig_time(ctx)),
        ("spectrum", "(b) Amplitude spectrum", lambda: _fig_spectrum(ctx, diag, lines)),
        ("orbit", "(c) Orbit of the shaft centre", lambda: _fig_orbit(ctx)),
        ("poincare", "(d) Poincaré section", lambda: _fig_poincare(ctx, diag)),
        ("phase_portraits", "Phase portraits", lambda: _fig_phase(ctx)),
        ("log_spectrum", "Log spectrum with kinematic lines", lambda: _fig_log(ctx, diag,
                                                                               lines)),
        ("envelope", "Envelope spectrum", lambda: _fig_envelope(ctx, diag)),
        ("full_spectrum", "Full spectrum", lambda: _fig_full(ctx)),
        ("waterfall", "Waterfall", lambda: _fig_waterfall(ctx)),
    ]
    figures = [_draw(k, t, out, fn) for k, t, fn in specs]
    diagnosis = None if diag is None else diag.as_json()
    if opts.fit:
        figures += _fit_figures(ctx, diag, fits, why, diagnosis, out)
    fr = ctx.bearing.frequencies(ctx.shaft_hz)
    summary: dict[str, object] = {
        "bag": str(data.path), "topic": ctx.record.topic,
        "quantity": ctx.block.quantity.name.lower(), "unit": ctx.block.unit,
        "channels": list(ctx.block.channel_names), "channel": ctx.channel,
        "probe": None if ctx.probe_xy is None else ctx.probe_name,
        "sample_rate_hz": ctx.fs, "duration_s": round(ctx.block.duration_s, 6),
        "shaft_hz": round(ctx.shaft_hz, 6), "shaft_rpm": round(60 * ctx.shaft_hz, 3),
        "shaft_hz_source": ctx.shaft_hz_source,
        "keyphasor_count": 0 if ctx.keyphasor_s is None else int(ctx.keyphasor_s.size),
        "bearing": ctx.bearing.name, "frequencies_hz": {k: round(v, 4) for k, v in
                                                        fr.as_dict().items()},
        "motion": None if diag is None else diag.motion.label,
        "healthy": None if diag is None else diag.healthy,
    }
    if ctx.keyphasor_s is None and ctx.block.quantity is Quantity.ACCELERATION:
        ctx.notes.append(f"no keyphasor: shaft speed {60 * ctx.shaft_hz:.1f} rev/min from "
                         f"the {ctx.shaft_hz_source}; sections and orbits cannot be formed")
    report = Report(html=out / "report.html", figures=figures, summary=summary,
                    diagnosis=diagnosis,
                    peaks=_peak_table(ctx, diag), notes=ctx.notes)
    write_html(report, data, embed=opts.embed)
    (out / "report.json").write_text(json.dumps(report.as_dict(), indent=2, default=str),
                                     encoding="utf-8")
    return report
