"""docs/foxglove/rotorcm_layout.json plots only what rotorcm view publishes: every message path
names a derived channel of the suite's default topics and a field its records hold (the
layout cannot be opened in Foxglove here; this keeps it in step with the records)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from rotorcm.apps.view.bridge import DERIVED_SUFFIX
from rotorcm.apps.view.derived import (
    LINE_LABELS,
    SampleDecimator,
    defect_lines,
    poincare_record,
    report_record,
    spectrum_record,
)
from rotorcm.messages import (
    FAULT_REPORT_TYPE,
    POINCARE_TYPE,
    SPECTRUM_TYPE,
    VIBRATION_TYPE,
    make_fault_report,
    make_poincare,
    make_spectrum,
)
from rotorcm.paths import repo_root
from rotorcm.signals import Quantity, VibrationBlock

LAYOUT = json.loads((repo_root() / "docs" / "foxglove" / "rotorcm_layout.json")
                    .read_text(encoding="utf-8"))
SIM_CHANNELS = ("disc_x", "disc_y", "journal_l_x", "journal_l_y", "journal_r_x", "journal_r_y")


def _records() -> dict[str, dict]:
    """One record of each derived channel, from messages shaped as the nodes publish them."""
    block = VibrationBlock(stamp_ns=0, frame_id="m", quantity=Quantity.DISPLACEMENT, unit="m",
                           sample_rate_hz=1000.0, first_sample_index=0,
                           channel_names=SIM_CHANNELS, samples=np.zeros((6, 10)))
    spec = make_spectrum(stamp_ns=0, frame_id="m", kind=0, f0=0.0, df=1.0,
                         amplitudes=np.ones((6, 50)), channel_names=SIM_CHANNELS,
                         window="hann", averages=1, amplitude_unit="m")
    env = make_spectrum(stamp_ns=0, frame_id="m", kind=1, f0=0.0, df=1.0,
                        amplitudes=np.ones((1, 50)), channel_names=("journal_r_y",),
                        window="hann", averages=1, amplitude_unit="(m)^2")
    sec = make_poincare(stamp_ns=0, frame_id="m", section=0, period_s=0.04,
                        points=np.zeros((5, 6)), coordinate_names=SIM_CHANNELS)
    rep = make_fault_report(stamp_ns=0, frame_id="m", machine_id="m", bearing="jis6306",
                            window_s=4.0, shaft_hz=25.0, vc_hz=76.0, motion_type="",
                            faults=[], peaks=[])
    lines = defect_lines("jis6306", 25.0)
    return {
        f"/vibration/displacement/{DERIVED_SUFFIX[VIBRATION_TYPE]}":
            SampleDecimator(1000.0).push(block)[0][1],
        f"/analysis/spectrum/{DERIVED_SUFFIX[SPECTRUM_TYPE]}": spectrum_record(spec, lines),
        f"/analysis/envelope_spectrum/{DERIVED_SUFFIX[SPECTRUM_TYPE]}":
            spectrum_record(env, lines),
        f"/analysis/poincare/{DERIVED_SUFFIX[POINCARE_TYPE]}": poincare_record(sec),
        f"/analysis/fault_report/{DERIVED_SUFFIX[FAULT_REPORT_TYPE]}": report_record(rep),
    }


def _paths() -> list[str]:
    out = []
    for cfg in LAYOUT["configById"].values():
        out += [p["value"] for p in cfg.get("paths", [])]
        if "xAxisPath" in cfg:
            out.append(cfg["xAxisPath"]["value"])
        if "topicPath" in cfg:
            out.append(cfg["topicPath"])
    return out


def test_layout_panels_are_all_placed():
    """Every configured panel appears in the mosaic, and nothing else does."""
    placed = re.findall(r'"([A-Za-z]+![a-z_]+)"', json.dumps(LAYOUT["layout"]))
    assert sorted(placed) == sorted(LAYOUT["configById"])
    kinds = {k.split("!")[0] for k in LAYOUT["configById"]}
    assert {"Plot", "RawMessages", "DiagnosticSummary"} <= kinds


@pytest.mark.parametrize("path", _paths())
def test_each_message_path_resolves_in_a_record(path):
    """``/topic.a.b[:]``: the topic is a derived channel and a.b a field of its record (an
    array where the path slices)."""
    records = _records()
    topic, _, fields = path.partition(".")
    assert topic in records, f"{topic} is not a channel rotorcm view publishes"
    value = records[topic]
    for name in fields.removesuffix("[:]").split("."):
        assert isinstance(value, dict) and name in value, f"{path}: no field {name}"
        value = value[name]
    assert isinstance(value, list) if fields.endswith("[:]") else not isinstance(value, dict)


def test_spectra_show_the_labelled_lines():
    """Both spectrum panels draw VC, BPFO and BPFI (and 1X) with those labels."""
    for key in ("Plot!spectrum", "Plot!envelope"):
        labels = {p["label"] for p in LAYOUT["configById"][key]["paths"]}
        assert set(LINE_LABELS.values()) <= labels
    assert LAYOUT["configById"]["DiagnosticSummary!status"]["topicToRender"] == "/diagnostics"
