"""Fit overlay of the report: the measured spectrum and the best-fit simulated one.

For a hypothesis sized by :func:`rotorcm.apps.fit.fit_diagnosis`, the forward model is run
again at the estimate (:func:`rotorcm.apps.fit.simulated_record`, the record the fit's misfit
came from: the model has no noise, so the run repeats exactly) and both records are shown as
the fit compared them: same quantity, same channel, flat-top Welch spectrum of the fit's
segment length (flat top: a line between bins keeps its level, < 0.1 dB scalloping [1]).
The evidence lines the fit matched are marked; the title holds the size with its 90 %
interval and the normalised misfit (docs/classification.md, "Fault size").

References
----------
.. [1] G. Heinzel, A. Rüdiger, R. Schilling, "Spectrum and spectral density estimation by
   the DFT", Max-Planck-Institut für Gravitationsphysik, 2002, §C (flat-top windows).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from fault_analyzer_node.spectra import Window, amplitude_spectrum
from rotorcm.apps.fit import FitOutcome, simulated_record
from rotorcm.apps.report._mpl import add_order_axis, new_figure, style
from rotorcm.apps.report.palette import TRACE, TRACE_2
from rotorcm.apps.report.units import display_unit
from rotorcm.errors import SignalError
from rotorcm.signals import VibrationBlock

__all__ = ["EVIDENCE_GID", "MEASURED_GID", "SIMULATED_GID", "FitOverlay", "fit_overlay_figure",
           "overlay_data"]

#: ``gid`` of the measured trace, the simulated trace and the evidence-line markers
MEASURED_GID = "measured"
SIMULATED_GID = "simulated"
EVIDENCE_GID = "evidence"
#: the y axis starts this factor below the 5 % quantile of the measured amplitude (the
#: noise-free simulation's floor lies decades lower and is not evidence)
FLOOR_MARGIN = 0.1


@dataclass(frozen=True, slots=True)
class FitOverlay:
    """The two spectra of one fitted hypothesis.

    Attributes
    ----------
    fault : str
        Hypothesis type (``inner_race_waviness``).
    channel : str
        Channel shown (one of those the fit compared).
    unit : str
        Stored unit of the amplitudes (SI, ``m``).
    freq_hz : ndarray
        Bin frequencies (Hz), common to both spectra.
    measured, simulated : ndarray
        Flat-top Welch amplitude (``unit``) of the measured and the best-fit record.
    lines_hz : tuple of float
        Evidence lines the fit matched (Hz); empty for a mean-position fit.
    nperseg : int
        Welch segment (samples).
    sample_rate_hz : float
        Sample rate (Hz).
    size_text : str
        Estimate and 90 % interval (``inner_waviness_pmax (µm): 1.4 [1.2, 1.6]``).
    parameter : str
        The simulator parameter fitted.
    value : float
        The estimate (SI).
    misfit : float
        Normalised misfit (1 = reproduced within σ per line).
    mean_position : bool
        The fit compared mean positions and RMS, not line levels.
    """

    fault: str
    channel: str
    unit: str
    freq_hz: np.ndarray
    measured: np.ndarray
    simulated: np.ndarray
    lines_hz: tuple[float, ...]
    nperseg: int
    sample_rate_hz: float
    size_text: str
    parameter: str
    value: float
    misfit: float
    mean_position: bool = False

    @property
    def resolution_hz(self) -> float:
        """Bin spacing (Hz)."""
        return self.sample_rate_hz / self.nperseg


def overlay_data(outcome: FitOutcome, blocks: Sequence[VibrationBlock],
                 channel: str | None = None) -> FitOverlay:
    """Measured and best-fit simulated spectra of a fitted hypothesis.

    Parameters
    ----------
    outcome : FitOutcome
        A fitted outcome (``size`` and ``setting`` set).
    blocks : sequence of VibrationBlock
        The measured records the fit was given; the one of the fit's quantity is used.
    channel : str, optional
        Channel to show when the fit compared it (default: the fit's first channel).

    Raises
    ------
    SignalError
        The outcome was not fitted, or no measured record of the fit's quantity is given.
    RotorcmError
        The re-simulation failed.
    """
    size, setting = outcome.size, outcome.setting
    if size is None or setting is None:
        msg = f"{outcome.hypothesis.type.value} was not fitted ({outcome.reason or 'no size'})"
        raise SignalError(msg)
    block = next((b for b in blocks if b.quantity is setting.quantity), None)
    if block is None:
        msg = f"no measured {setting.quantity.name.lower()} record to compare with"
        raise SignalError(msg)
    name = channel if channel in setting.channel_names else setting.channel_names[0]
    sim = simulated_record(setting, outcome.best_theta)
    n = min(setting.nperseg, block.n_samples, sim.n_samples)
    fs = setting.sample_rate_hz
    spec_m = amplitude_spectrum(block.channel(name), fs, nperseg=n, window=Window.FLATTOP)
    spec_s = amplitude_spectrum(sim.channel(name), fs, nperseg=n, window=Window.FLATTOP)
    return FitOverlay(fault=outcome.hypothesis.type.value, channel=name, unit=block.unit,
                      freq_hz=np.asarray(spec_m.freq, dtype=np.float64),
                      measured=np.asarray(spec_m.amplitude, dtype=np.float64).ravel(),
                      simulated=np.asarray(spec_s.amplitude, dtype=np.float64).ravel(),
                      lines_hz=setting.lines_hz, nperseg=n, sample_rate_hz=fs,
                      size_text=outcome.size_text(), parameter=size.parameter,
                      value=size.value, misfit=size.misfit, mean_position=setting.mean_position)


def fit_overlay_figure(ov: FitOverlay, *, fmax_hz: float, shaft_hz: float | None = None,
                       grade: str | None = None) -> Figure:
    """Measured (dark) and best-fit simulated (brown) spectra on a log amplitude axis.

    Parameters
    ----------
    ov : FitOverlay
        The spectra (:func:`overlay_data`).
    fmax_hz : float
        Upper end of the frequency axis (Hz); raised to show every evidence line.
    shaft_hz : float, optional
        Shaft speed (Hz) for the top order axis.
    grade : str, optional
        Extra title line, e.g. the ISO 21940-11 balance quality of an unbalance fit.

    Returns
    -------
    Figure
        Traces carry the gids :data:`MEASURED_GID` and :data:`SIMULATED_GID`; the evidence
        lines are marked by dashed ticks and by triangles at the measured line levels
        (gid :data:`EVIDENCE_GID`).
    """
    du = display_unit(ov.unit)
    nyq = ov.sample_rate_hz / 2
    top = max([fmax_hz, *(1.1 * f for f in ov.lines_hz)])
    fmax = min(nyq, top)
    f = ov.freq_hz
    keep = (f > 0) & (f <= fmax)
    m, s = ov.measured[keep] * du.factor, ov.simulated[keep] * du.factor
    pos = m[m > 0]
    floor = FLOOR_MARGIN * float(np.quantile(pos, 0.05)) if pos.size else 1e-12
    peak = max(float(np.max(m)) if m.size else 1.0, float(np.max(s)) if s.size else 1.0)
    with style():
        fig = new_figure(9.0, 4.8)
        ax = fig.subplots()
        ax.semilogy(f[keep], np.maximum(m, floor), color=TRACE, lw=0.9, zorder=3,
                    label=f"measured {ov.channel}", gid=MEASURED_GID)
        name = ov.parameter[:-2] if ov.parameter.endswith("_m") else ov.parameter
        value = (f"{ov.value * 1e6:.3g} µm" if ov.parameter.endswith("_m")
                 else f"{ov.value:.3g}")
        ax.semilogy(f[keep], np.maximum(s, floor), color=TRACE_2, lw=0.9, alpha=0.85,
                    zorder=4, label=f"simulated, best fit {name} = {value}", gid=SIMULATED_GID)
        trans = ax.get_xaxis_transform()
        shown = [x for x in ov.lines_hz if 0 < x <= fmax]
        for k, x in enumerate(shown):
            ax.plot([x, x], [0.0, 0.08], transform=trans, color="#555555", lw=1.0, ls="--",
                    zorder=2, label=None if k else f"evidence lines of the fit ({len(shown)})")
        if shown:
            idx = np.clip(np.rint(np.asarray(shown) / ov.resolution_hz).astype(np.int64), 0,
                          f.size - 1)
            ax.plot(f[idx], np.maximum(ov.measured[idx] * du.factor, floor), ls="none",
                    marker="v", ms=5, color="#555555", zorder=5, gid=EVIDENCE_GID)
        ax.set_xlim(0.0, fmax)
        ax.set_ylim(floor, peak * 3.0)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"amplitude ({du.label}, flat-top Welch, log scale)")
        if shaft_hz:
            add_order_axis(ax, shaft_hz)
        what = ("fitted on the mean position and RMS of every channel" if ov.mean_position
                else f"misfit {ov.misfit:.2f} (1 = within 1 dB per line)")
        title = (f"Fit of {ov.fault.replace('_', ' ')}: {ov.size_text}, {what}\n"
                 f"{ov.channel}, segment {ov.nperseg} samples "
                 f"(resolution {ov.resolution_hz:.3g} Hz)")
        if grade:
            title += f"\n{grade}"
        ax.set_title(title)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    return fig
