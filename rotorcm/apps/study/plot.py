"""Figures of study results: bifurcation diagram (1-D) and stability map (2-D).

- 1-D study (one axis with more than one value): every kept Poincaré value of one
  coordinate against the swept parameter (docs/model.md §5 "Bifurcation diagram"), dots coloured by
  the point's motion type.
- 2-D study (two axes with more than one value): the motion type of every point as a
  categorical map (period-1, period-2, period-k ≥ 3, quasi-periodic, chaotic, unknown,
  failed) and, with ``amplitude``, a second panel with that column (e.g. ``disc_x_pp_m``).
  Grid/list axes give a cell map; a random axis gives a scatter plot.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa

from rotorcm.apps.study.errors import StudyResultsError
from rotorcm.apps.study.spec import RandomAxis, StudySpec
from rotorcm.apps.study.store import read_results, read_study

__all__ = ["MOTION_CLASSES", "motion_class", "plot_results"]

#: categories of the stability map (label, colour)
MOTION_CLASSES: tuple[tuple[str, str], ...] = (
    ("period-1", "#2c7bb6"),
    ("period-2", "#abd9e9"),
    ("period-k≥3", "#66bd63"),
    ("quasi-periodic", "#fdae61"),
    ("chaotic", "#d7191c"),
    ("unknown", "#bababa"),
    ("failed", "#000000"),
)


def motion_class(status: str, motion: str) -> int:
    """Index into :data:`MOTION_CLASSES` of one point."""
    if status != "ok":
        return 6
    if motion.startswith("period-"):
        k = int(motion.split("-", 1)[1])
        return 0 if k == 1 else 1 if k == 2 else 2
    names = [c[0] for c in MOTION_CLASSES]
    return names.index(motion) if motion in names else 5


def _active_axes(spec: StudySpec) -> list[int]:
    return [k for k, n in enumerate(spec.shape) if n > 1]


def plot_results(results: str | Path, output: str | Path, *, coordinate: str | None = None,
                 amplitude: str | None = None, dpi: int = 120) -> Path:
    """Draw the bifurcation diagram (1-D study) or the stability map (2-D study).

    Parameters
    ----------
    results : str or Path
        Results dataset written by :func:`rotorcm.apps.study.run_study`.
    output : str or Path
        Image file (PNG, SVG or PDF by suffix).
    coordinate : str, optional
        Poincaré coordinate of the bifurcation diagram (default the first kept one).
    amplitude : str, optional
        Column drawn as a second map of a 2-D study (e.g. ``disc_x_pp_m``).
    dpi : int
        Resolution of raster output.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    StudyResultsError
        Not a dataset, no point yet, unknown coordinate/column, or a study with more than
        two swept axes of length > 1.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = read_study(results)
    active = _active_axes(spec)
    if len(active) > 2:
        msg = (f"{results}: {len(active)} axes with more than one value (shape {spec.shape}); "
               "plot draws 1-D and 2-D studies")
        raise StudyResultsError(msg)
    table = read_results(results)
    if table.num_rows == 0:
        msg = f"{results}: no point computed yet"
        raise StudyResultsError(msg)
    out = Path(output)
    if len(active) <= 1:
        fig = _bifurcation(plt, spec, table, active[0] if active else 0, coordinate)
    else:
        fig = _stability(plt, spec, table, active, amplitude)
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return out


def _axis_label(spec: StudySpec, k: int) -> tuple[str, str]:
    axis = spec.axes[k]
    name = axis.parameters[0]
    return name, name + (" (random)" if isinstance(axis, RandomAxis) else "")


def _legend(ax, present: set[int], *, below: bool = False) -> None:
    from matplotlib.patches import Patch

    handles = [Patch(color=MOTION_CLASSES[i][1], label=MOTION_CLASSES[i][0])
               for i in sorted(present)]
    if below:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  fontsize=8, ncol=4, title="motion", title_fontsize=8)
    else:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                  title="motion", title_fontsize=8)


def _classes(table: pa.Table) -> np.ndarray:
    status = table.column("status").to_pylist()
    motion = (table.column("motion").to_pylist() if "motion" in table.column_names
              else ["unknown"] * len(status))
    return np.array([motion_class(s, m) for s, m in zip(status, motion, strict=True)])


def _bifurcation(plt, spec: StudySpec, table: pa.Table, k: int, coordinate: str | None):
    coord = coordinate or spec.keep.poincare[0]
    col = f"poincare_{coord}"
    if col not in table.column_names:
        msg = (f"no Poincaré coordinate {coord!r} in the results; kept: "
               + ", ".join(spec.keep.poincare))
        raise StudyResultsError(msg)
    pname, label = _axis_label(spec, k)
    x = table.column(pname).to_numpy()
    secs = table.column(col).to_pylist()
    cls = _classes(table)
    unit = "m/s" if coord.endswith("_velocity") else "m"
    scale, prefix = (1e6, "µ") if unit == "m" else (1e3, "m")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = [c[1] for c in MOTION_CLASSES]
    for xi, sec, ci in zip(x, secs, cls, strict=True):
        if sec:
            ax.plot(np.full(len(sec), xi), np.asarray(sec) * scale, color=colours[ci],
                    marker=".", markersize=1.2, linestyle="none")
    failed = x[cls == 6]
    if failed.size:
        ax.plot(failed, np.zeros_like(failed), "kx", markersize=4)
    ax.set_xlabel(label)
    ax.set_ylabel(f"{coord} at the section ({prefix}{unit})")
    ax.set_title(f"{spec.name}: bifurcation diagram ({table.num_rows}/{spec.n_points} points)")
    ax.grid(alpha=0.3)
    _legend(ax, set(cls.tolist()))
    return fig


def _stability(plt, spec: StudySpec, table: pa.Table, active: list[int], amplitude: str | None):
    from matplotlib.colors import BoundaryNorm, ListedColormap

    kx, ky = active
    px, lx = _axis_label(spec, kx)
    py, ly = _axis_label(spec, ky)
    cls = _classes(table)
    panels = 2 if amplitude else 1
    if amplitude and amplitude not in table.column_names:
        msg = f"no column {amplitude!r} in the results; columns: " + ", ".join(
            c for c in table.column_names if not c.startswith("poincare_"))
        raise StudyResultsError(msg)
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels + 1.5, 5), squeeze=False)
    cmap = ListedColormap([c[1] for c in MOTION_CLASSES])
    norm = BoundaryNorm(np.arange(len(MOTION_CLASSES) + 1) - 0.5, cmap.N)
    gridded = not any(isinstance(spec.axes[k], RandomAxis) for k in active)
    ix = table.column(f"index_{kx}").to_numpy()
    iy = table.column(f"index_{ky}").to_numpy()
    xv, yv = table.column(px).to_numpy(), table.column(py).to_numpy()
    tables = spec.axis_tables()
    values: list[tuple[np.ndarray, str, object, object]] = [(cls.astype(float), "motion", cmap,
                                                            norm)]
    if amplitude:
        values.append((table.column(amplitude).to_numpy(zero_copy_only=False).astype(float),
                       amplitude, "viridis", None))
    for ax, (v, title, cm, nm) in zip(axes[0], values, strict=True):
        if gridded:
            grid = np.full((spec.shape[ky], spec.shape[kx]), np.nan)
            grid[iy, ix] = v
            gx, gy = tables[kx][:, 0], tables[ky][:, 0]
            ox, oy = np.argsort(gx), np.argsort(gy)
            grid = grid[np.ix_(oy, ox)]
            im = ax.pcolormesh(_edges(gx[ox]), _edges(gy[oy]), np.ma.masked_invalid(grid),
                               cmap=cm, norm=nm, shading="flat")
        else:
            im = ax.scatter(xv, yv, c=v, cmap=cm, norm=nm, s=18)
        ax.set_xlabel(lx)
        ax.set_ylabel(ly)
        ax.set_title(title)
        if title != "motion":
            fig.colorbar(im, ax=ax, label=amplitude)
    _legend(axes[0][0], set(cls.tolist()), below=True)
    fig.suptitle(f"{spec.name}: stability map ({table.num_rows}/{spec.n_points} points)")
    return fig


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted-or-not axis values (midpoints, extrapolated at the ends)."""
    v = np.asarray(v, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5]) if v[0] == 0 else v[0] * np.array([0.9, 1.1])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
