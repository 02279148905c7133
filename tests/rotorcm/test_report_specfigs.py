"""Spectral figures: cascade segments and run-up detection, plotted values and limits."""

from __future__ import annotations

import numpy as np

from fault_analyzer_node.families import kinematic_lines
from fault_analyzer_node.spectra import amplitude_spectrum, full_spectrum
from rotorcm.apps.report import specfigs
from rotorcm.apps.report.specfigs import Peak
from rotorcm.bearings import load_preset


def test_cascade_of_a_constant_tone():
    """A 50 Hz sine of amplitude 2: every segment spectrum peaks at 50 Hz with amplitude 2;
    segment speeds come from the keyphasor (25 Hz) when given."""
    fs = 1000.0
    t = np.arange(8000) / fs
    kp = np.arange(0, 8.0, 1 / 25.0)
    c = specfigs.cascade(2.0 * np.sin(2 * np.pi * 50.0 * t), fs, n_segments=8, keyphasor_s=kp)
    assert c.amplitude.shape[0] == 8
    np.testing.assert_allclose(c.freq[np.argmax(c.amplitude, axis=1)], 50.0)
    np.testing.assert_allclose(c.amplitude.max(axis=1), 2.0, rtol=1e-6)
    np.testing.assert_allclose(c.t_s, (np.arange(8) + 0.5))
    np.testing.assert_allclose(c.speed_hz, 25.0)


def test_waterfall_axis_is_speed_for_a_run_up():
    """Keyphasor rate rising 10 → 20 Hz: the waterfall's vertical axis is the speed (rpm)."""
    fs = 1000.0
    t = np.arange(8000) / fs
    # shaft angle θ(t) = 2π(10 t + 0.625 t²): speed 10 → 20 Hz over 8 s
    revs = np.arange(1, int(10 * 8 + 0.625 * 64))
    kp = (-10 + np.sqrt(100 + 4 * 0.625 * revs)) / (2 * 0.625)
    c = specfigs.cascade(np.sin(2 * np.pi * (10 * t + 0.625 * t * t)), fs, n_segments=8,
                         keyphasor_s=kp)
    assert np.all(np.diff(c.speed_hz) > 0) and 9 < c.speed_hz[0] < 12 < 18 < c.speed_hz[-1]
    fig = specfigs.waterfall_figure(c, unit="m", title="run-up", fmax_hz=100.0)
    assert fig.axes[0].get_ylabel() == "shaft speed (rev/min)"
    c2 = specfigs.cascade(np.sin(2 * np.pi * 50 * t), fs, n_segments=8, shaft_hz=25.0)
    fig2 = specfigs.waterfall_figure(c2, unit="m", title="steady", fmax_hz=100.0)
    assert fig2.axes[0].get_ylabel() == "segment centre time (s)"


def test_amplitude_figure_shows_micrometres_and_labels():
    """A 3 µm line at 40 Hz is drawn at 3 (µm), the axis stops at fmax, the label is drawn."""
    fs = 1000.0
    t = np.arange(4000) / fs
    s = amplitude_spectrum(3e-6 * np.sin(2 * np.pi * 40.0 * t), fs)
    fig = specfigs.amplitude_spectrum_figure(s, unit="m", title="t", fmax_hz=200.0,
                                             shaft_hz=40.0, peaks=[Peak(40.0, 3e-6, "1X")])
    ax = fig.axes[0]
    y = ax.lines[0].get_ydata()
    assert np.max(y) == np.float64(np.max(y)) and abs(np.max(y) - 3.0) < 1e-6
    assert ax.get_xlim() == (0.0, 200.0)
    assert "1X" in [tx.get_text() for tx in ax.texts]
    assert "µm" in ax.get_ylabel() and "Hz" in ax.get_xlabel()


def test_log_spectrum_marks_every_fundamental_family():
    """The log spectrum draws a marker line for each family present (1X, VC, BPFI, BSF, FTF)."""
    b = load_preset("jis6306")
    fs_hz = 1000.0 / 60.0
    lines = kinematic_lines(fs_hz, b, fmax_hz=200.0)
    fs = 2000.0
    t = np.arange(12000) / fs
    f_vc = b.frequencies(fs_hz).vc_hz
    s = amplitude_spectrum(1e-6 * np.sin(2 * np.pi * f_vc * t) + 1e-9 * np.sin(t), fs)
    fig = specfigs.log_spectrum_figure(s, unit="m", title="t", fmax_hz=200.0, shaft_hz=fs_hz,
                                       lines=lines, peaks=[Peak(f_vc, 1e-6, "VC")])
    ax = fig.axes[0]
    xs = {round(float(ln.get_xdata()[0]), 3) for ln in ax.lines[1:]}
    fr = b.frequencies(fs_hz)
    for f in (fs_hz, fr.vc_hz, fr.bpfi_hz, fr.bsf_hz, fr.ftf_hz):
        assert round(f, 3) in xs
    legend = [tx.get_text() for tx in ax.get_legend().get_texts()]
    assert "varying compliance / BPFO" in legend and "BPFI" in legend


def test_full_spectrum_figure_splits_forward_and_backward():
    """Forward circular whirl of radius 5 µm at 30 Hz: the forward trace peaks at +30 Hz."""
    fs = 1000.0
    t = np.arange(2000) / fs
    s = full_spectrum(5e-6 * np.cos(2 * np.pi * 30 * t), 5e-6 * np.sin(2 * np.pi * 30 * t), fs)
    fig = specfigs.full_spectrum_figure(s, unit="m", title="f", fmax_hz=100.0)
    fwd, bwd = fig.axes[0].lines[:2]
    k = int(np.argmax(fwd.get_ydata()))
    assert abs(fwd.get_xdata()[k] - 30.0) < 1e-9 and abs(fwd.get_ydata()[k] - 5.0) < 1e-6
    assert np.max(bwd.get_ydata()) < 0.05
