"""Figure plumbing: labels never overlap, no pyplot, figures are Agg Figures."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from rotorcm.apps.report._mpl import LabelItem, new_figure, place_labels, save_png, style


def test_crowded_labels_never_overlap(tmp_path):
    """60 labels on 0…10: every placed box is disjoint from every other; the rest is
    counted; the strongest label is always placed."""
    with style():
        fig = new_figure(6.0, 3.0)
        ax = fig.subplots()
        ax.set_xlim(0, 10)
        rng = np.random.default_rng(1)
        items = [LabelItem(float(x), f"L{i}", "k", float(p)) for i, (x, p) in
                 enumerate(zip(rng.uniform(0, 10, 60), rng.uniform(0, 1, 60), strict=True))]
        fig.canvas.draw()
        boxes, skipped = place_labels(ax, items, n_rows=3)
    assert len(boxes) + skipped == 60 and skipped > 0
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)
    texts = {t.get_text() for t in ax.texts}
    assert max(items, key=lambda it: it.priority).text in texts
    assert len(ax.texts) == len(boxes)
    save_png(fig, tmp_path / "l.png")
    assert (tmp_path / "l.png").read_bytes()[:4] == b"\x89PNG"


def test_labels_outside_axes_are_skipped():
    """A label at x beyond the limits is not drawn."""
    with style():
        fig = new_figure()
        ax = fig.subplots()
        ax.set_xlim(0, 1)
        boxes, skipped = place_labels(ax, [LabelItem(5.0, "far", "k")])
    assert boxes == [] and skipped == 1


def test_report_never_imports_pyplot():
    """Drawing every figure kind leaves matplotlib.pyplot unimported (no global state)."""
    code = (
        "import sys, numpy as np\n"
        "from rotorcm.apps.report import timefigs, specfigs, bifurcation\n"
        "t = np.arange(500) / 500.0\n"
        "timefigs.time_history_figure(t, [('x', np.sin(t))], unit='m', title='t')\n"
        "timefigs.orbit_figure(np.sin(t), np.cos(t), unit='m', title='o')\n"
        "c = specfigs.cascade(np.sin(60 * t), 500.0, n_segments=4, shaft_hz=10.0)\n"
        "specfigs.waterfall_figure(c, unit='m', title='w', fmax_hz=100.0)\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
