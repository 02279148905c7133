"""HTML writer: bag text is escaped, undrawn figures say why, bifurcation page."""

from __future__ import annotations

import json

import numpy as np

from rotorcm.apps.cli.main import main
from rotorcm.apps.report.bifurcation import from_arrays
from rotorcm.apps.report.html import write_bifurcation_html
from rotorcm.apps.report.samples import write_records_bag
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock


def test_metadata_text_is_escaped(tmp_path):
    """A custom_data value with markup shows as text, never as a tag; one accelerometer
    channel without keyphasor gives the plain reasons for the x–y figures."""
    fs = 4000.0
    t = np.arange(8000) / fs
    x = np.sin(2 * np.pi * 300 * t) * (1 + np.sign(np.sin(2 * np.pi * 20 * t)))
    block = VibrationBlock(stamp_ns=0, frame_id="acc", quantity=Quantity.ACCELERATION,
                           unit="m/s^2", sample_rate_hz=fs, first_sample_index=0,
                           channel_names=("acc",), samples=x[None, :])
    shaft = ShaftReference(stamp_ns=0, frame_id="shaft", keyphasor_ns=np.zeros(0, np.int64),
                           first_revolution_index=0, shaft_speed_hz=20.0, shaft_angle_rad=0.0,
                           interval_s=2.0)
    meta = {"source": "<script>alert(1)</script>", "bearing": "skf6205", "rpm": 1200.0}
    bag = write_records_bag(tmp_path / "b", {"vibration/acceleration": block}, shaft,
                            custom_data={"rotorcm.import": json.dumps(meta)})
    assert main(["report", str(bag), "-o", str(tmp_path / "o")]) == 0
    html = (tmp_path / "o" / "report.html").read_text(encoding="utf-8")
    assert "<script>" not in html and "&lt;script&gt;" in html
    assert "Not drawn: an orbit needs an x–y pair of shaft displacement probes" in html
    assert "1200" in html and "skf6205" in html


def test_bifurcation_page_lists_cases(tmp_path):
    """The sweep page links the PNG and gives values and points per case."""
    d = from_arrays("shaft_speed_hz", [1.0, 2.0, 3.0], np.ones((3, 4)),
                    cases=["linear", "linear", "cubic"])
    html = write_bifurcation_html(tmp_path / "r.html", d, source=tmp_path / "s.npz",
                                  png="bifurcation.png").read_text(encoding="utf-8")
    assert "src='bifurcation.png'" in html
    assert "<td>linear</td><td class='num'>2</td><td class='num'>8</td>" in html
    assert "<td>cubic</td><td class='num'>1</td><td class='num'>4</td>" in html
