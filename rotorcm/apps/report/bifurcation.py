"""Bifurcation diagrams: Poincaré samples against a swept parameter (docs/model.md §5, seed 002).

At every value of the swept parameter a sweep keeps ~100 once-per-period section samples
of one coordinate (seed 002: the disc horizontal displacement ``x_d`` against rotating
speed). A period-1 attractor is one dot per value, period-k is k dots, quasi-periodic or
chaotic motion a vertical smear. Several cases (with / without waviness, linear / cubic
shaft) are drawn as stacked panels sharing the parameter axis.

Data come in long form (one row per section sample): parameter value, sample, case label.
:func:`load_bifurcation` reads that from a ``.npz`` (keys below) or a ``.csv`` written by
a sweep; :func:`plot_bifurcation` draws and saves it.

``.npz`` keys (first match wins): parameter values ``values`` | ``parameter_values``
(shape (n,) or long form (m,)); samples ``samples`` | ``points`` | ``x_m`` | ``x`` (shape
(n, k) with NaN padding, or (m,) long form); optional ``case`` (long form, str), the
parameter name ``parameter`` | ``param`` (a string with unit suffix such as
``shaft_speed_hz``), ``coordinate`` (str), ``sample_unit``, ``section`` (str). This reads
the files of ``rotorcm sweep`` (:func:`rotorcm.apps.sweep.save_sweep`: ``param``,
``values``, ``x_m`` (n, k), ``section``).
``.csv``: a header; first column the parameter (its header is the name), one column named
``case`` (optional); the sample column is ``sample``, ``disc_x_m``, ``x_m`` or ``x`` if
present, else the last column.
A directory is read as a ``rotorcm study run`` results dataset (:func:`from_study`): the
first swept axis is the parameter, every combination of the other swept axes is a case.

References
----------
.. [1] ``docs/model.md`` §5 "Bifurcation diagram", §4.3 (seed 002 figures).
"""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from rotorcm.apps.report._mpl import new_figure, save_png, style
from rotorcm.apps.report.palette import TRACE
from rotorcm.apps.report.units import display_unit
from rotorcm.errors import RotorcmError

__all__ = [
    "BifurcationData",
    "BifurcationError",
    "bifurcation_figure",
    "bifurcation_report",
    "from_arrays",
    "from_study",
    "is_sweep_data",
    "load_bifurcation",
    "parameter_axis",
    "plot_bifurcation",
]


class BifurcationError(RotorcmError):
    """Sweep data that cannot be drawn (missing keys, shape mismatch, no finite sample)."""


#: name suffix -> (factor to display, axis unit)
_SUFFIX_UNITS: tuple[tuple[str, float, str], ...] = (
    ("_rad_per_s", 1.0, "rad/s"), ("_rpm", 1.0, "rev/min"), ("_hz", 1.0, "Hz"),
    ("_kg", 1.0, "kg"), ("_n_per_m3", 1.0, "N/m³"), ("_n_per_m", 1.0, "N/m"),
    ("_m", 1e6, "µm"), ("_rad", 1.0, "rad"),
)


def parameter_axis(name: str) -> tuple[float, str]:
    """Display factor and axis label of a swept parameter from its SI-suffixed name.

    ``shaft_speed_hz`` → (1, "shaft speed (Hz)"), ``radial_gap_m`` → (1e6, "radial gap (µm)").
    """
    for suffix, factor, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return factor, f"{name[: -len(suffix)].replace('_', ' ')} ({unit})"
    return 1.0, name.replace("_", " ")


@dataclass(frozen=True, slots=True)
class BifurcationData:
    """Long-form bifurcation data.

    Attributes
    ----------
    parameter : str
        Swept parameter name with its unit suffix (``shaft_speed_hz``).
    values : ndarray, shape (m,)
        Parameter value of each sample (SI).
    samples : ndarray, shape (m,)
        Section sample (``sample_unit``).
    cases : ndarray of str, shape (m,)
        Case label of each sample (``""`` when one case).
    coordinate : str
        What was sampled (``disc x``).
    sample_unit : str
        Unit of the samples (``m``).
    """

    parameter: str
    values: np.ndarray = field(repr=False)
    samples: np.ndarray = field(repr=False)
    cases: np.ndarray = field(repr=False)
    coordinate: str = "disc x"
    sample_unit: str = "m"

    @property
    def n_points(self) -> int:
        """Number of finite samples."""
        return int(np.count_nonzero(np.isfinite(self.samples) & np.isfinite(self.values)))

    @property
    def case_labels(self) -> list[str]:
        """Case labels in order of first appearance."""
        seen: dict[str, None] = {}
        for c in self.cases.tolist():
            seen.setdefault(str(c), None)
        return list(seen)


def from_arrays(
    parameter: str,
    values: np.ndarray,
    samples: np.ndarray,
    *,
    cases: Sequence[str] | np.ndarray | None = None,
    coordinate: str = "disc x",
    sample_unit: str = "m",
) -> BifurcationData:
    """Build :class:`BifurcationData` from grid form or long form.

    Parameters
    ----------
    values : array_like, shape (n,) or (m,)
        Parameter values: one per grid point (with ``samples`` (n, k)) or one per sample.
    samples : array_like, shape (n, k) or (m,)
        Section samples; NaN entries (padding, failed runs) are ignored.
    cases : sequence of str, optional
        Case label per grid point (n) or per sample (m).

    Raises
    ------
    BifurcationError
        Shapes that do not match.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    s = np.asarray(samples, dtype=np.float64)
    c = None if cases is None else np.asarray(cases).astype(str).reshape(-1)
    if s.ndim == 2:
        if s.shape[0] != v.size:
            msg = f"samples of shape {s.shape} need {s.shape[0]} parameter values, got {v.size}"
            raise BifurcationError(msg)
        k = s.shape[1]
        v = np.repeat(v, k)
        if c is not None:
            if c.size != s.shape[0]:
                msg = f"{c.size} case labels for {s.shape[0]} grid points"
                raise BifurcationError(msg)
            c = np.repeat(c, k)
        s = s.reshape(-1)
    elif s.ndim != 1 or s.size != v.size:
        msg = f"long-form samples ({s.shape}) and values ({v.shape}) must have one entry each"
        raise BifurcationError(msg)
    if c is None:
        c = np.full(s.size, "", dtype=object).astype(str)
    elif c.size != s.size:
        msg = f"{c.size} case labels for {s.size} samples"
        raise BifurcationError(msg)
    return BifurcationData(parameter=str(parameter), values=v, samples=s, cases=c,
                           coordinate=coordinate, sample_unit=sample_unit)


def _first(d: Mapping[str, np.ndarray], keys: Sequence[str], path: Path) -> np.ndarray:
    for k in keys:
        if k in d:
            return np.asarray(d[k])
    msg = f"{path}: none of the keys {', '.join(keys)} (has {', '.join(sorted(d)) or 'none'})"
    raise BifurcationError(msg)


def _text(d: Mapping[str, np.ndarray], key: str, default: str) -> str:
    return str(np.asarray(d[key]).reshape(-1)[0]) if key in d else default


def _case_text(name: str, value: float) -> str:
    factor, label = parameter_axis(name)
    unit = label[label.rfind("(") + 1: -1] if label.endswith(")") else ""
    base = label[: label.rfind("(")].strip() if unit else label
    return f"{base} = {value * factor:.4g} {unit}".strip()


def from_study(path: str | os.PathLike[str], *, coordinate: str | None = None) -> BifurcationData:
    """Bifurcation data of a ``rotorcm study`` results dataset (:mod:`rotorcm.apps.study`).

    Parameters
    ----------
    path : str or Path
        Results directory written by ``rotorcm study run``.
    coordinate : str, optional
        Kept Poincaré coordinate (default the study's first, e.g. ``disc_x``).

    Raises
    ------
    BifurcationError
        Not a results dataset, or the coordinate was not kept.
    """
    from rotorcm.apps.study.store import read_results, read_study
    from rotorcm.errors import RotorcmError as _Err

    try:
        spec = read_study(Path(path))
        table = read_results(Path(path))
    except _Err as exc:
        msg = f"{path}: {exc}"
        raise BifurcationError(msg) from None
    coord = coordinate or spec.keep.poincare[0]
    col = f"poincare_{coord}"
    if col not in table.column_names:
        msg = f"{path}: no Poincaré coordinate {coord!r}; kept: {', '.join(spec.keep.poincare)}"
        raise BifurcationError(msg)
    active = [k for k, n in enumerate(spec.shape) if n > 1] or [0]
    x_name = spec.axes[active[0]].parameters[0]
    others = [p for k in active[1:] for p in spec.axes[k].parameters]
    xs = table.column(x_name).to_numpy(zero_copy_only=False)
    secs = table.column(col).to_pylist()
    labels = [", ".join(_case_text(p, float(v)) for p, v in zip(
        others, row, strict=True)) for row in zip(*(table.column(p).to_pylist()
                                                    for p in others), strict=True)] \
        if others else [""] * len(secs)
    vals, samp, cases = [], [], []
    for xv, sec, lab in zip(xs, secs, labels, strict=True):
        sec = sec or [float("nan")]
        vals += [float(xv)] * len(sec)
        samp += [float(v) for v in sec]
        cases += [lab] * len(sec)
    unit = "m/s" if coord.endswith("_velocity") else "m"
    return from_arrays(x_name, np.array(vals), np.array(samp), cases=cases,
                       coordinate=coord.replace("_", " "), sample_unit=unit)


def load_bifurcation(path: str | os.PathLike[str]) -> BifurcationData:
    """Read sweep output (``.npz`` or ``.csv``, formats in the module docstring).

    Raises
    ------
    BifurcationError
        Missing file, unknown suffix, missing keys/columns, or non-numeric values.
    """
    p = Path(path)
    if p.is_dir():
        return from_study(p)
    if not p.is_file():
        msg = f"sweep data not found: {p}"
        raise BifurcationError(msg)
    if p.suffix == ".npz":
        try:
            with np.load(p, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (OSError, ValueError) as exc:
            msg = f"{p}: not a readable .npz ({exc})"
            raise BifurcationError(msg) from None
        name = _text(d, "parameter", _text(d, "param", "parameter"))
        coord = _text(d, "coordinate", "disc x")
        if "section" in d:
            coord = f"{coord} ({_text(d, 'section', '')} section)"
        return from_arrays(name, _first(d, ("values", "parameter_values"), p),
                           _first(d, ("samples", "points", "x_m", "x"), p),
                           cases=d.get("case", d.get("cases")), coordinate=coord,
                           sample_unit=_text(d, "sample_unit", "m"))
    if p.suffix == ".csv":
        with p.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
        if len(rows) < 2:
            msg = f"{p}: needs a header and at least one row"
            raise BifurcationError(msg)
        head = [h.strip() for h in rows[0]]
        ci = head.index("case") if "case" in head else None
        si = next((head.index(k) for k in ("sample", "disc_x_m", "x_m", "x") if k in head),
                  len(head) - 1)
        try:
            vals = np.array([float(r[0]) for r in rows[1:]])
            samp = np.array([float(r[si]) if r[si].strip() else np.nan for r in rows[1:]])
        except (ValueError, IndexError) as exc:
            msg = f"{p}: non-numeric parameter/sample value ({exc})"
            raise BifurcationError(msg) from None
        cases = None if ci is None else [r[ci] for r in rows[1:]]
        coord = head[si].removesuffix("_m").replace("_", " ")
        return from_arrays(head[0], vals, samp, cases=cases, coordinate=coord)
    msg = f"{p}: unknown sweep data format {p.suffix!r} (expected .npz or .csv)"
    raise BifurcationError(msg)


def bifurcation_figure(data: BifurcationData, *, title: str | None = None) -> Figure:
    """One panel per case: samples (display unit) against the parameter.

    Raises
    ------
    BifurcationError
        No finite sample.
    """
    if data.n_points == 0:
        msg = "bifurcation data hold no finite sample"
        raise BifurcationError(msg)
    fx, xlabel = parameter_axis(data.parameter)
    du = display_unit(data.sample_unit)
    labels = data.case_labels
    with style():
        fig = new_figure(8.0, 1.0 + 2.6 * len(labels))
        axes = fig.subplots(len(labels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, lab in zip(axes, labels, strict=True):
            sel = (data.cases == lab) & np.isfinite(data.samples) & np.isfinite(data.values)
            ax.plot(data.values[sel] * fx, data.samples[sel] * du.factor, ls="none",
                    marker=",", color=TRACE, rasterized=True)
            ax.plot(data.values[sel] * fx, data.samples[sel] * du.factor, ls="none",
                    marker=".", ms=1.2, color=TRACE, alpha=0.6)
            ax.set_ylabel(f"{data.coordinate} ({du.label})")
            if lab:
                ax.set_title(lab, loc="left", fontsize=10)
        axes[-1].set_xlabel(xlabel)
        n_vals = np.unique(data.values[np.isfinite(data.values)]).size
        fig.suptitle(title or f"Bifurcation diagram: {data.coordinate} at the Poincaré "
                     f"section vs {xlabel}\n{n_vals} parameter values, {data.n_points} "
                     "section points")
    return fig


def plot_bifurcation(
    data: BifurcationData | str | os.PathLike[str],
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
) -> Path:
    """Draw a bifurcation diagram and save it as PNG.

    Parameters
    ----------
    data : BifurcationData or path
        Data, or a ``.npz`` / ``.csv`` file (:func:`load_bifurcation`).
    path : str or Path
        Output PNG.

    Returns
    -------
    Path
        The PNG written.

    Raises
    ------
    BifurcationError
        Unreadable or empty data.
    """
    d = data if isinstance(data, BifurcationData) else load_bifurcation(data)
    return save_png(bifurcation_figure(d, title=title), Path(path))


def is_sweep_data(path: str | os.PathLike[str]) -> bool:
    """True for a ``.npz``/``.csv`` sweep file or a ``rotorcm study`` results directory."""
    p = Path(path)
    return (p.is_file() and p.suffix in (".npz", ".csv")) or (p / "_common_metadata").is_file()


def bifurcation_report(path: str | os.PathLike[str], out_dir: str | os.PathLike[str], *,
                       coordinate: str | None = None) -> tuple[Path, BifurcationData]:
    """``<out_dir>/bifurcation.png`` and a ``report.html`` around it, from sweep data.

    Returns
    -------
    (html_path, data)

    Raises
    ------
    BifurcationError
        Unreadable or empty data.
    """
    from rotorcm.apps.report.html import write_bifurcation_html

    p = Path(path)
    data = from_study(p, coordinate=coordinate) if p.is_dir() else load_bifurcation(p)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plot_bifurcation(data, out / "bifurcation.png")
    return write_bifurcation_html(out / "report.html", data, source=p,
                                  png="bifurcation.png"), data
