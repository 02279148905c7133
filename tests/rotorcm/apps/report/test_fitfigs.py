"""Fit overlay figure: measured and best-fit simulated spectra, asserted on the figure data.

The "measured" record is the simulator itself at a known inner-race waviness (order 9,
Pmax 1.5 µm, docs/model.md §4.3) with 1 nm displacement noise (seed fixed), 3 s long; the
fit outcome is set at that size, so the overlay's simulated record (a shorter, noise-free
run of the forward model) must peak where the measured one does: at the evidence lines of
the fit, each within 1.5 dB of the measured level (flat-top levels repeat to a fraction of a
dB between runs of one model; 1.5 dB allows the noise and the Welch averaging).
"""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.classify import FaultType, Hypothesis
from fault_analyzer_node.model_fit import SizeEstimate
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.fit import RECIPES, FitOutcome, FitSetting
from rotorcm.apps.report.fitfigs import (
    EVIDENCE_GID,
    MEASURED_GID,
    SIMULATED_GID,
    fit_overlay_figure,
    overlay_data,
)
from rotorcm.errors import SignalError
from rotorcm.signals import Quantity

FS, SHAFT_HZ, ORDER, PMAX = 5000.0, 40.0, 9, 1.5e-6
NPERSEG = 4096


@pytest.fixture(scope="module")
def overlay():
    machine = SimParams.from_preset("jis6306", shaft_speed_hz=SHAFT_HZ, eccentricity_m=1e-5,
                                    inner_waviness_order=ORDER)
    lines = tuple(f for f in RECIPES[FaultType.INNER_RACE_WAVINESS].lines(
        SHAFT_HZ, machine.bearing, ORDER) if 0 < f < 0.45 * FS)
    measured = machine.with_updates(inner_waviness_pmax_m=PMAX, noise_displacement_m=1e-9,
                                    noise_seed=7)
    disp, _, _ = chunk_to_records(simulate(measured, 3.0, FS, 0.5))
    setting = FitSetting(machine, ("inner_waviness_pmax_m",), Quantity.DISPLACEMENT,
                         tuple(disp.channel_names), FS, NPERSEG, 2 * NPERSEG / FS, 0.5, lines)
    size = SizeEstimate("inner_waviness_pmax_m", PMAX, 0.9 * PMAX, 1.1 * PMAX, "m", 0.3, 0.3,
                        True, 20)
    outcome = FitOutcome(Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.9, 0.5, "test", ORDER),
                         size, order=ORDER, setting=setting)
    ov = overlay_data(outcome, [disp], "disc_x")
    return ov, fit_overlay_figure(ov, fmax_hz=500.0, shaft_hz=SHAFT_HZ), outcome, [disp]


def _trace(fig, gid):
    (line,) = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == gid]
    return np.asarray(line.get_xdata()), np.asarray(line.get_ydata())


def test_overlay_has_the_measured_and_the_simulated_trace_on_one_axis(overlay):
    ov, fig, _, _ = overlay
    fm, am = _trace(fig, MEASURED_GID)
    fsim, asim = _trace(fig, SIMULATED_GID)
    assert np.array_equal(fm, fsim) and fm.size > 100
    assert np.all(am > 0) and np.all(asim > 0)
    # the figure shows the fit's own settings: flat-top segment, the channel, µm
    assert ov.nperseg == NPERSEG and ov.channel == "disc_x"
    assert ov.resolution_hz == pytest.approx(FS / NPERSEG)
    ax = fig.axes[0]
    assert "µm" in ax.get_ylabel() and "Hz" in ax.get_xlabel()
    assert "inner_waviness_pmax (µm): 1.5 [1.35, 1.65]" in ax.get_title()
    assert "misfit 0.30" in ax.get_title()
    # the axis reaches past the last evidence line (fmax raised from 500 Hz)
    assert ax.get_xlim()[1] >= max(ov.lines_hz)


def _line_levels(f, a, lines):
    """Peak (±2 bins) and its height over the median of the bins 5–20 away (dB)."""
    out = []
    for line in lines:
        k = int(np.argmin(np.abs(f - line)))
        around = np.r_[a[max(k - 20, 0):max(k - 4, 0)], a[k + 5:k + 21]]
        peak = float(np.max(a[max(k - 2, 0):k + 3]))
        out.append((peak, 20 * np.log10(peak / np.median(around))))
    return out


def test_simulated_spectrum_peaks_at_the_fitted_lines(overlay):
    ov, fig, _, _ = overlay
    f, sim = _trace(fig, SIMULATED_GID)
    _, meas = _trace(fig, MEASURED_GID)
    shown = [x for x in ov.lines_hz if x <= f[-1]]
    m, s = _line_levels(f, meas, shown), _line_levels(f, sim, shown)
    # the evidence lines standing 10 dB out of the measured spectrum on this channel (the
    # others lie in the skirts of neighbouring lines; the fit weighs all six channels)
    strong = [j for j, (_, over) in enumerate(m) if over > 10.0]
    assert len(strong) >= 3, m
    for j in strong:
        assert s[j][1] > 6.0, (shown[j], s[j], m[j])  # a peak of the best-fit spectrum
        assert abs(20 * np.log10(s[j][0] / m[j][0])) < 1.5, (shown[j], s[j], m[j])


def test_a_wrong_size_does_not_reproduce_the_lines(overlay):
    """Control: the overlay's simulated trace is the run at the outcome's size; a tenth of
    it leaves the strong evidence lines well below the measured ones."""
    import dataclasses

    ov, _, outcome, blocks = overlay
    small = SizeEstimate("inner_waviness_pmax_m", PMAX / 10, PMAX / 11, PMAX / 9, "m", 5.0,
                         5.0, True, 20)
    wrong = overlay_data(dataclasses.replace(outcome, size=small), blocks, "disc_x")
    m = _line_levels(ov.freq_hz, ov.measured, ov.lines_hz)
    w = _line_levels(wrong.freq_hz, wrong.simulated, ov.lines_hz)
    strong = [j for j, (_, over) in enumerate(m) if over > 10.0]
    assert np.median([20 * np.log10(w[j][0] / m[j][0]) for j in strong]) < -6.0


def test_evidence_lines_are_marked_at_the_measured_levels(overlay):
    ov, fig, _, _ = overlay
    (marks,) = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == EVIDENCE_GID]
    shown = [x for x in ov.lines_hz if x <= fig.axes[0].get_xlim()[1]]
    assert np.allclose(marks.get_xdata(), shown, atol=ov.resolution_hz)


def test_an_unfitted_outcome_has_no_overlay():
    h = Hypothesis(FaultType.INNER_RACE_WAVINESS, 0.9, 0.5, "test", None)
    with pytest.raises(SignalError, match=r"not fitted.*wave order not identified"):
        overlay_data(FitOutcome(h, None, "wave order not identified"), [])


def test_a_mean_position_fit_is_shown_without_evidence_lines(overlay):
    """A clearance fit compares mean positions and RMS, no lines: the spectra are still
    overlaid, no evidence line is marked, and the title says what was fitted."""
    import dataclasses

    _, _, outcome, blocks = overlay
    setting = dataclasses.replace(outcome.setting, parameters=("radial_gap_m",), lines_hz=(),
                                  mean_position=True)
    size = SizeEstimate("radial_gap_m", 2.0e-5, 1.9e-5, 2.1e-5, "m", 0.5, 0.5, True, 20)
    h = Hypothesis(FaultType.EXCESSIVE_CLEARANCE, 0.8, 0.5, "test", None)
    ov = overlay_data(FitOutcome(h, size, setting=setting), blocks, "journal_l_y")
    fig = fit_overlay_figure(ov, fmax_hz=500.0)
    ax = fig.axes[0]
    assert ov.channel == "journal_l_y" and ov.lines_hz == ()
    assert not [ln for ln in ax.get_lines() if ln.get_gid() == EVIDENCE_GID]
    assert "mean position and RMS" in ax.get_title()
    assert "radial_gap (µm): 20 [19, 21]" in ax.get_title()
    assert ax.get_xlim()[1] == pytest.approx(500.0)


def test_the_balance_grade_gets_a_title_line_of_its_own(overlay):
    ov, _, _, _ = overlay
    grade = "ISO 21940-11 at 2400 rpm: e·Ω = 22.7 mm/s, meets G 40"
    title = fit_overlay_figure(ov, fmax_hz=500.0, grade=grade).axes[0].get_title()
    assert title.splitlines()[-1] == grade
