"""Frequency-domain report figures: amplitude, labelled log, envelope, full spectra, cascade.

Frequency axes are in Hz with an optional top axis in shaft orders; kinematic lines are
drawn in the family colours of :mod:`rotorcm.apps.report.palette`; text labels are placed by
:func:`rotorcm.apps.report._mpl.place_labels` and never overlap (labels that do not fit are
left out and the count is printed on the figure).

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520 (envelope spectra, defect families).
.. [2] A. Muszynska, *Rotordynamics*, CRC 2005, §2 (full spectrum, cascade plots).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory

from fault_analyzer_node.families import Family, Line
from fault_analyzer_node.spectra import Spectrum, amplitude_spectrum
from rotorcm.apps.report._mpl import LabelItem, add_order_axis, new_figure, place_labels, style
from rotorcm.apps.report.palette import FAMILY_COLOURS, TRACE, TRACE_2, LineKind, family_colour
from rotorcm.apps.report.units import display_unit
from rotorcm.bearings import BearingGeometry

__all__ = [
    "Cascade",
    "Peak",
    "amplitude_spectrum_figure",
    "cascade",
    "envelope_figure",
    "full_spectrum_figure",
    "log_spectrum_figure",
    "waterfall_figure",
]


@dataclass(frozen=True, slots=True)
class Peak:
    """A labelled spectral peak (Hz, spectrum unit, label; ``""`` = unexplained)."""

    freq_hz: float
    amplitude: float
    label: str


def _row(spec: Spectrum, row: int) -> np.ndarray:
    a = np.asarray(spec.amplitude, dtype=np.float64)
    return a[row] if a.ndim == 2 else a


def _label_colour(label: str, lines: Sequence[Line]) -> str:
    """Colour of a peak label: its line's family, else the family named in the label."""
    for ln in lines:
        if ln.label == label:
            return family_colour(ln.family)
    base = label.split("+")[0].split("-")[0]
    for key, kind in (("BPFI", LineKind.BPFI), ("BPFO", LineKind.VC), ("VC", LineKind.VC),
                      ("BSF", LineKind.BALL), ("FTF", LineKind.FTF), ("X", LineKind.SHAFT)):
        if key in base:
            return FAMILY_COLOURS[kind if base == label else LineKind.SIDEBAND]
    return FAMILY_COLOURS[LineKind.SIDEBAND]


def _legend(ax: object, kinds: Sequence[LineKind], loc: str = "upper right") -> None:
    handles = [Line2D([], [], color=FAMILY_COLOURS[k], lw=1.5, ls="--", label=k.value)
               for k in kinds]
    ax.legend(handles=handles, loc=loc, ncols=min(4, len(handles)),  # type: ignore[attr-defined]
              framealpha=0.9, bbox_to_anchor=(0.0, -0.18, 1.0, 0.0), mode="expand")


def _skipped_note(ax: object, n: int) -> None:
    if n:
        title = ax.get_title()  # type: ignore[attr-defined]
        ax.set_title(f"{title}\n({n} weaker label(s) left out: no room)")  # type: ignore[attr-defined]


def _headroom(ax: object, y_max: float, *, log: bool, fraction: float = 0.30,
              y_min: float | None = None) -> None:
    """Leave the top ``fraction`` of the axes free for the label rows."""
    lo = ax.get_ylim()[0] if y_min is None else y_min  # type: ignore[attr-defined]
    if log:
        lo = max(lo, 1e-300)
        span = np.log10(max(y_max, lo * 10)) - np.log10(lo)
        ax.set_ylim(lo, 10 ** (np.log10(lo) + span / (1 - fraction)))  # type: ignore[attr-defined]
    else:
        ax.set_ylim(lo, lo + (y_max - lo) / (1 - fraction))  # type: ignore[attr-defined]


def _on_trace(freq: np.ndarray, amp: np.ndarray, f: float, fallback: float) -> float:
    """Height of the drawn trace at its local maximum within ±2 bins of ``f``."""
    if freq.size < 2:
        return fallback
    k = int(np.searchsorted(freq, f))
    lo, hi = max(0, k - 2), min(freq.size, k + 3)
    return float(np.max(amp[lo:hi])) if hi > lo else fallback


def _peak_labels(ax: Axes, peaks: Sequence[Peak], lines: Sequence[Line], scale: float,
                 *, n_rows: int = 4, trace: tuple[np.ndarray, np.ndarray] | None = None) -> int:
    """Marker at every labelled peak, its label in the free band (each label text once, at
    its strongest peak) and a dotted leader from label to marker; returns the skipped count.
    Markers sit on the drawn ``trace`` (freq, displayed amplitude) when given (the peak
    amplitudes are window-corrected and lie above the bin values).
    """
    tf, ta = trace if trace is not None else (np.zeros(0), np.zeros(0))

    def height(p: Peak) -> float:
        return _on_trace(tf, ta, p.freq_hz, p.amplitude * scale)

    best: dict[str, Peak] = {}
    for p in peaks:
        if p.label and (p.label not in best or p.amplitude > best[p.label].amplitude):
            best[p.label] = p
    for p in peaks:
        if p.label:
            ax.plot(p.freq_hz, height(p), marker="v", ms=4, ls="none",
                    color=_label_colour(p.label, lines), zorder=4)
    trans = blended_transform_factory(ax.transData, ax.transAxes)
    to_axes = ax.transAxes.inverted()

    def leader(item: LabelItem, y_axes: float) -> None:
        pk = best[item.text]
        y_pk = float(to_axes.transform(ax.transData.transform((pk.freq_hz, height(pk))))[1])
        if y_axes - 0.01 > y_pk + 0.03:
            ax.plot([pk.freq_hz, pk.freq_hz], [y_pk + 0.03, y_axes - 0.005], transform=trans,
                    color=item.colour, lw=0.5, ls=":", zorder=3)

    items = [LabelItem(p.freq_hz, p.label, _label_colour(p.label, lines), p.amplitude)
             for p in best.values()]
    _, skipped = place_labels(ax, items, n_rows=n_rows, on_place=leader)
    return skipped


def amplitude_spectrum_figure(
    spec: Spectrum,
    *,
    row: int = 0,
    unit: str,
    title: str,
    fmax_hz: float,
    shaft_hz: float | None = None,
    peaks: Sequence[Peak] = (),
    lines: Sequence[Line] = (),
    n_labels: int = 8,
) -> Figure:
    """(b) Amplitude spectrum on a linear scale, strongest labelled peaks marked.

    Parameters
    ----------
    spec : Spectrum
        One-sided amplitude spectrum (Hz).
    row : int
        Channel row of a multi-channel spectrum.
    unit : str
        Stored unit of the amplitude.
    fmax_hz : float
        Upper end of the frequency axis (Hz).
    shaft_hz : float, optional
        Shaft speed (Hz) for the top order axis.
    peaks : sequence of Peak
        Labelled peaks; the ``n_labels`` strongest labelled ones get text.
    lines : sequence of Line
        Kinematic lines (for the label colours).
    """
    du = display_unit(unit)
    f = np.asarray(spec.freq)
    a = _row(spec, row) * du.factor
    keep = f <= fmax_hz
    with style():
        fig = new_figure(8.0, 4.2)
        ax = fig.subplots()
        ax.plot(f[keep], a[keep], color=TRACE, lw=0.9)
        ax.set_xlim(0.0, fmax_hz)
        ax.set_ylim(0.0, None)
        _headroom(ax, float(np.max(a[keep])) if keep.any() else 1.0, log=False, y_min=0.0)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"amplitude ({du.label})")
        if shaft_hz:
            add_order_axis(ax, shaft_hz)
        ax.set_title(title)
        top = sorted((p for p in peaks if p.label and p.freq_hz <= fmax_hz),
                     key=lambda p: -p.amplitude)[:n_labels]
        _skipped_note(ax, _peak_labels(ax, top, lines, du.factor, n_rows=3,
                                       trace=(f[keep], a[keep])))
    return fig


#: line families drawn as markers on the labelled log spectrum (sidebands only when a peak)
_MARKED = (Family.SHAFT, Family.VC, Family.BPFI, Family.BALL, Family.FTF, Family.WAVINESS)


def log_spectrum_figure(
    spec: Spectrum,
    *,
    row: int = 0,
    unit: str,
    title: str,
    fmax_hz: float,
    shaft_hz: float,
    lines: Sequence[Line],
    peaks: Sequence[Peak] = (),
) -> Figure:
    """Logarithmic amplitude spectrum with every kinematic line marked and peaks labelled.

    Each line of the families 1X…nX, VC and harmonics, BPFI, BSF/2BSF, FTF and (when
    given) the waviness family is a dashed tick in its family colour along the bottom of
    the axes; every labelled peak gets a marker and its label (rows, no overlap).

    Parameters
    ----------
    lines : sequence of Line
        Kinematic (and waviness) lines up to ``fmax_hz``.
    peaks : sequence of Peak
        Peaks with their labels (unlabelled peaks are not annotated).
    """
    du = display_unit(unit)
    f = np.asarray(spec.freq)
    a = _row(spec, row) * du.factor
    keep = (f > 0) & (f <= fmax_hz)
    pos = a[keep][a[keep] > 0]
    floor = float(np.quantile(pos, 0.02)) if pos.size else 1e-12
    kinds: list[LineKind] = []
    with style():
        fig = new_figure(9.0, 5.0)
        ax = fig.subplots()
        ax.semilogy(f[keep], np.maximum(a[keep], floor * 0.5), color=TRACE, lw=0.8, zorder=3)
        ax.set_xlim(0.0, fmax_hz)
        _headroom(ax, float(np.max(pos)) if pos.size else 1.0, log=True, y_min=floor * 0.3,
                  fraction=0.25)
        trans = ax.get_xaxis_transform()
        for ln in lines:
            if ln.family not in _MARKED or ln.freq_hz > fmax_hz:
                continue
            c = family_colour(ln.family)
            height = 0.10 if ln.harmonic == 1 else 0.06
            ax.plot([ln.freq_hz, ln.freq_hz], [0.0, height], transform=trans, color=c,
                    lw=1.3, ls="--", zorder=2)
            kind = LineKind[ln.family.name]
            if kind not in kinds:
                kinds.append(kind)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"amplitude ({du.label}, log scale)")
        add_order_axis(ax, shaft_hz)
        ax.set_title(title)
        shown = [p for p in peaks if p.label and 0 < p.freq_hz <= fmax_hz]
        _skipped_note(ax, _peak_labels(ax, shown, lines, du.factor, n_rows=5,
                                       trace=(f[keep], np.maximum(a[keep], floor * 0.5))))
        _legend(ax, kinds)
    return fig


def _defect_lines(shaft_hz: float, bearing: BearingGeometry,
                  n_harmonics: int) -> list[tuple[str, float, LineKind, int]]:
    fr = bearing.frequencies(shaft_hz)
    out: list[tuple[str, float, LineKind, int]] = []
    for name, base, kind in (("BPFO", fr.bpfo_hz, LineKind.VC), ("BPFI", fr.bpfi_hz,
                             LineKind.BPFI), ("2BSF", 2 * fr.bsf_hz, LineKind.BALL),
                             ("FTF", fr.ftf_hz, LineKind.FTF)):
        for h in range(1, n_harmonics + 1):
            out.append((name if h == 1 else f"{h}{name}" if name != "2BSF" else f"{2 * h}BSF",
                        h * base, kind, h))
    return out


def envelope_figure(
    ses: Spectrum,
    *,
    shaft_hz: float,
    bearing: BearingGeometry,
    title: str,
    fmax_hz: float,
    n_harmonics: int = 4,
    band_hz: tuple[float, float] | None = None,
    peaks: Sequence[Peak] = (),
) -> Figure:
    """Squared envelope spectrum with BPFO, BPFI, 2BSF, FTF and their harmonics marked.

    Parameters
    ----------
    ses : Spectrum
        Squared envelope spectrum (normalised, –).
    bearing : BearingGeometry
        Bearing whose defect frequencies are marked (harmonics 1…``n_harmonics``).
    band_hz : (float, float), optional
        Demodulation band (Hz), printed in the title.
    peaks : sequence of Peak
        Labelled envelope peaks (markers only for labelled ones; labels for fundamentals
        and peaks).
    """
    f = np.asarray(ses.freq)
    a = _row(ses, 0)
    keep = (f > 0) & (f <= fmax_hz)
    kinds: list[LineKind] = []
    with style():
        fig = new_figure(9.0, 4.8)
        ax = fig.subplots()
        ax.plot(f[keep], a[keep], color=TRACE, lw=0.8, zorder=3)
        ax.set_xlim(0.0, fmax_hz)
        _headroom(ax, float(np.max(a[keep])) if keep.any() else 1.0, log=False, y_min=0.0)
        items: list[LabelItem] = []
        for name, fd, kind, h in _defect_lines(shaft_hz, bearing, n_harmonics):
            if fd > fmax_hz:
                continue
            ax.axvline(fd, color=FAMILY_COLOURS[kind], lw=1.0 if h == 1 else 0.8, ls="--",
                       alpha=0.9 if h == 1 else 0.6, zorder=2)
            if kind not in kinds:
                kinds.append(kind)
            k = int(np.argmin(np.abs(f - fd)))
            items.append(LabelItem(fd, name, FAMILY_COLOURS[kind],
                                   float(a[k]) + (1e3 if h == 1 else 0.0)))
        _, skipped = place_labels(ax, items, n_rows=4)
        for p in peaks:
            if p.label and p.freq_hz <= fmax_hz:
                ax.plot(p.freq_hz, _on_trace(f[keep], a[keep], p.freq_hz, p.amplitude),
                        marker="v", ms=4, zorder=4,
                        color=_label_colour(p.label, ()), ls="none")
        _skipped_note(ax, skipped)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("squared-envelope amplitude (relative, –)")
        add_order_axis(ax, shaft_hz)
        band = "" if band_hz is None else f", band {band_hz[0]:.0f}–{band_hz[1]:.0f} Hz"
        ax.set_title(f"{title}{band}")
        _legend(ax, kinds)
    return fig


def full_spectrum_figure(
    spec: Spectrum,
    *,
    unit: str,
    title: str,
    fmax_hz: float,
    shaft_hz: float | None = None,
) -> Figure:
    """Full spectrum of an x–y pair: forward whirl at +f, backward whirl at −f [2]_.

    Parameters
    ----------
    spec : Spectrum
        Two-sided full spectrum (Hz, ascending from −fs/2).
    """
    du = display_unit(unit)
    f = np.asarray(spec.freq)
    a = _row(spec, 0) * du.factor
    keep = np.abs(f) <= fmax_hz
    with style():
        fig = new_figure(8.0, 4.2)
        ax = fig.subplots()
        fwd = keep & (f >= 0)
        bwd = keep & (f <= 0)
        ax.plot(f[fwd], a[fwd], color=TRACE, lw=0.9, label="forward whirl (+f)")
        ax.plot(f[bwd], a[bwd], color=TRACE_2, lw=0.9, label="backward whirl (−f)")
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_xlim(-fmax_hz, fmax_hz)
        ax.set_ylim(0.0, None)
        ax.set_xlabel("frequency (Hz; negative = backward whirl)")
        ax.set_ylabel(f"whirl radius ({du.label})")
        if shaft_hz:
            add_order_axis(ax, shaft_hz)
        ax.legend(loc="upper left")
        ax.set_title(title)
    return fig


@dataclass(frozen=True, slots=True)
class Cascade:
    """Spectra of consecutive segments.

    Attributes
    ----------
    freq : ndarray, shape (n_freq,)
        Frequency (Hz).
    amplitude : ndarray, shape (n_segments, n_freq)
        Amplitude per segment (unit of the signal).
    t_s : ndarray, shape (n_segments,)
        Segment centre times (s from the record start).
    speed_hz : ndarray, shape (n_segments,)
        Shaft speed per segment (Hz; NaN when unknown).
    """

    freq: np.ndarray
    amplitude: np.ndarray
    t_s: np.ndarray
    speed_hz: np.ndarray


def cascade(
    x: np.ndarray,
    sample_rate_hz: float,
    *,
    n_segments: int = 12,
    keyphasor_s: np.ndarray | None = None,
    shaft_hz: float | None = None,
) -> Cascade:
    """Amplitude spectra of ``n_segments`` equal consecutive segments of ``x``.

    The speed of a segment is the mean keyphasor rate inside it (``keyphasor_s`` in
    seconds from the first sample), else ``shaft_hz``.

    Raises
    ------
    SignalError
        Record too short for the segment count (from the spectrum).
    """
    xa = np.asarray(x, dtype=np.float64).reshape(-1)
    n_seg = max(2, min(int(n_segments), xa.size // 64))
    seg_len = xa.size // n_seg
    rows = xa[: n_seg * seg_len].reshape(n_seg, seg_len)
    spec = amplitude_spectrum(rows, sample_rate_hz)
    t = (np.arange(n_seg) + 0.5) * seg_len / sample_rate_hz
    speed = np.full(n_seg, np.nan if shaft_hz is None else float(shaft_hz))
    if keyphasor_s is not None and keyphasor_s.size >= 3:
        kp = np.asarray(keyphasor_s, dtype=np.float64)
        rate_t = 0.5 * (kp[1:] + kp[:-1])
        rate = 1.0 / np.diff(kp)
        edges = np.arange(n_seg + 1) * seg_len / sample_rate_hz
        for i in range(n_seg):
            sel = (rate_t >= edges[i]) & (rate_t < edges[i + 1])
            if np.any(sel):
                speed[i] = float(np.mean(rate[sel]))
    return Cascade(freq=spec.freq, amplitude=np.asarray(spec.amplitude), t_s=t, speed_hz=speed)


def waterfall_figure(
    data: Cascade,
    *,
    unit: str,
    title: str,
    fmax_hz: float,
    shaft_hz: float | None = None,
    run_up_threshold: float = 0.05,
) -> Figure:
    """Waterfall (cascade): segment spectra stacked over time, or over speed for a run-up.

    The spectra are drawn as offset traces (each scaled to the largest amplitude of the
    whole cascade); the vertical axis is the speed (rev/min) when the segment speeds span
    more than ``run_up_threshold`` of their mean, else time (s).
    """
    du = display_unit(unit)
    f = data.freq
    keep = f <= fmax_hz
    amp = data.amplitude[:, keep] * du.factor
    sp = data.speed_hz
    run_up = bool(np.all(np.isfinite(sp)) and np.ptp(sp) > run_up_threshold * np.mean(sp))
    y = sp * 60.0 if run_up else data.t_s
    step = float(np.median(np.diff(y))) if y.size > 1 else 1.0
    step = step if step != 0 else 1.0
    peak = float(np.max(amp)) or 1.0
    with style():
        fig = new_figure(8.0, 5.2)
        ax = fig.subplots()
        for i in range(amp.shape[0] - 1, -1, -1):
            trace = y[i] + 2.5 * step * amp[i] / peak
            ax.fill_between(f[keep], y[i], trace, color="white", zorder=2 * (amp.shape[0] - i))
            ax.plot(f[keep], trace, color=TRACE, lw=0.7, zorder=2 * (amp.shape[0] - i) + 1)
        ax.set_xlim(0.0, fmax_hz)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("shaft speed (rev/min)" if run_up else "segment centre time (s)")
        if shaft_hz:
            add_order_axis(ax, shaft_hz)
        ax.grid(False)
        ax.set_title(f"{title} (largest peak = {peak:.3g} {du.label})")
    return fig
