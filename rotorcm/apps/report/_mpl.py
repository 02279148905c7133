"""Matplotlib plumbing of the report figures: Agg figures without pyplot, saving, labels.

Figures are :class:`matplotlib.figure.Figure` objects with an Agg canvas attached; pyplot
is never imported, so no global figure registry fills up and no GUI backend is touched.
Style comes from :data:`rotorcm.apps.report.palette.RC_PARAMS` inside ``rc_context`` (never set
globally).

Label placement (:func:`place_labels`) is greedy in display space: labels are taken in
priority order and put in the lowest free row of a band at the top of the axes; a label
that fits nowhere is left out (and counted), so labels never overlap.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox, blended_transform_factory

if TYPE_CHECKING:
    from matplotlib.axes._secondary_axes import SecondaryAxis

from rotorcm.apps.report.palette import RC_PARAMS

__all__ = ["LabelItem", "add_order_axis", "new_figure", "place_labels", "save_png", "style"]


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Report rc parameters for the artists created inside the block."""
    with mpl.rc_context(RC_PARAMS):  # type: ignore[arg-type]  # keys checked by matplotlib
        yield


def new_figure(width_in: float = 8.0, height_in: float = 4.0) -> Figure:
    """A Figure with an Agg canvas (call inside :func:`style`), constrained layout."""
    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: str | Path, *, dpi: float = 100.0, colours: int = 256) -> Path:
    """Write ``fig`` as PNG to ``path`` (parents created); returns the path.

    The RGBA rendering is reduced to an adaptive palette of ``colours`` colours (line
    figures hold few colours; the file is 3–4 times smaller, which matters for embedded
    reports and committed examples); ``colours=0`` keeps full RGBA.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with style():
        if not colours:
            fig.savefig(p, format="png", dpi=dpi)
            return p
        from PIL import Image

        fig.set_dpi(dpi)
        canvas = fig.canvas
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]
        img = Image.fromarray(rgba[..., :3].copy(), "RGB")
        img.quantize(colors=int(colours), method=Image.Quantize.FASTOCTREE).save(
            p, format="PNG", optimize=True)
    return p


def add_order_axis(ax: Axes, shaft_hz: float) -> SecondaryAxis:
    """Secondary top axis in shaft orders (``f / shaft_hz``) for a frequency axis in Hz."""
    fs = float(shaft_hz)
    sec = ax.secondary_xaxis("top", functions=(lambda f: np.asarray(f) / fs,
                                               lambda o: np.asarray(o) * fs))
    sec.set_xlabel("order (multiples of shaft speed, –)")
    return sec


@dataclass(frozen=True, slots=True)
class LabelItem:
    """One label wanted at data x ``x`` (axis unit), drawn in ``colour``; higher priority first."""

    x: float
    text: str
    colour: str
    priority: float = 0.0


def place_labels(
    ax: Axes,
    items: Sequence[LabelItem],
    *,
    top: float = 0.97,
    n_rows: int = 4,
    pad_px: float = 3.0,
    fontsize: float = 8.0,
    on_place: Callable[[LabelItem, float], None] | None = None,
) -> tuple[list[Bbox], int]:
    """Put text labels in rows at the top of ``ax`` without any two overlapping.

    Parameters
    ----------
    ax : Axes
        Axes whose x limits are final (labels outside them are skipped).
    items : sequence of LabelItem
        Wanted labels; taken in descending ``priority``.
    top : float
        Axes-fraction y of the first row's top edge.
    n_rows : int
        Rows available below ``top``.
    pad_px : float
        Minimum horizontal gap between labels of one row (pixels).
    fontsize : float
        Label font size (pt).
    on_place : callable, optional
        Called as ``on_place(item, y_axes)`` for every placed label (e.g. a leader line).

    Returns
    -------
    (bboxes, n_skipped)
        Display-space boxes of the placed labels and the number left out.
    """
    fig = ax.figure
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    trans = blended_transform_factory(ax.transData, ax.transAxes)
    lo, hi = sorted(ax.get_xlim())
    ax_box = ax.get_window_extent(renderer)
    rows: list[list[Bbox]] = [[] for _ in range(n_rows)]
    placed: list[Bbox] = []
    skipped = 0
    row_h: float | None = None
    for item in sorted(items, key=lambda it: -it.priority):
        if not lo <= item.x <= hi:
            skipped += 1
            continue
        txt = ax.text(item.x, top, item.text, transform=trans, ha="center", va="top",
                      fontsize=fontsize, color=item.colour, clip_on=False, zorder=5)
        box = txt.get_window_extent(renderer)
        if row_h is None:
            row_h = box.height * 1.15 / max(ax_box.height, 1.0)
        done = False
        for r in range(n_rows):
            y = top - r * row_h
            txt.set_y(y)
            box = txt.get_window_extent(renderer)
            if box.x0 < ax_box.x0 - 2 or box.x1 > ax_box.x1 + 2:
                break
            grown = Bbox.from_extents(box.x0 - pad_px, box.y0, box.x1 + pad_px, box.y1)
            if not any(grown.overlaps(b) for b in rows[r]):
                rows[r].append(box)
                placed.append(box)
                if on_place is not None:
                    on_place(item, y - row_h)
                done = True
                break
        if not done:
            txt.remove()
            skipped += 1
    return placed, skipped
