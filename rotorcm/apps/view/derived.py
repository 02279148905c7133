"""Plot-ready records for Foxglove from the suite's messages (no ROS, no Foxglove).

Foxglove's Plot panel plots a scalar field of a stream of messages against their time, or
one array against another array of the same message ("XY" plots). The suite's own messages
carry channel-major arrays (``VibrationChunk.samples``, ``Spectrum.amplitudes``), which no
plotting tool reads as a time series, so the view derives JSON records from them:

- :class:`SampleDecimator`: a vibration stream as one record per (decimated) sample,
  ``{"disc_x": ..., "disc_y": ..., ...}``, stamped with the sample's time, for time traces
  and orbits;
- :func:`spectrum_record`: a ``Spectrum`` as ``frequency_hz[]`` and one amplitude array per
  channel, plus the kinematic lines (1X, VC, BPFO, BPFI: keys of :data:`LINE_LABELS`) as
  stems on the same axis;
- :func:`poincare_record`: a ``PoincareSection`` as ``x[]``/``y[]`` (first two coordinates)
  and every coordinate by name, for a scatter;
- :func:`report_record`: a ``FaultReport`` as one line of text and its hypotheses.

No spectrum is computed here: the spectra are the analyzer's own (``analysis/spectrum``,
``analysis/envelope_spectrum``), only laid out for plotting. Non-finite values become
``null`` (JSON has no NaN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotorcm.errors import PresetError
from rotorcm.signals import VibrationBlock
from rotorcm.validation import check_range

__all__ = [
    "LINE_LABELS",
    "SampleDecimator",
    "defect_lines",
    "poincare_record",
    "report_record",
    "spectrum_record",
]

#: kinematic lines drawn on the spectra, record key -> label (VC = BPFO for a fixed outer
#: ring, docs/model.md); the keys are identifiers, as Foxglove message paths need
LINE_LABELS = {"shaft_1x": "1X", "vc": "VC", "bpfo": "BPFO", "bpfi": "BPFI"}
_KINDS = {0: "amplitude", 1: "envelope", 2: "order", 3: "full"}


def _finite_list(values: np.ndarray) -> list[float | None]:
    """``values`` as a JSON-ready list, non-finite entries as None."""
    arr = np.asarray(values, dtype=np.float64)
    out: list[float | None] = arr.tolist()
    if not np.isfinite(arr).all():
        for i in np.flatnonzero(~np.isfinite(arr)):
            out[int(i)] = None
    return out


@dataclass
class SampleDecimator:
    """Per-sample records of one vibration stream, decimated to at most ``max_rate_hz``.

    Each output sample is the mean of ``k`` consecutive input samples (a boxcar
    anti-alias filter; ``k = ceil(fs / max_rate_hz)``), stamped at the centre of its
    ``k`` samples. Samples left over at the end of a block are carried into the next one
    when that block continues the stream (``first_sample_index`` contiguous, same rate and
    channels); otherwise the stream restarts and the leftover is dropped (a gap).

    Parameters
    ----------
    max_rate_hz : float
        Highest output rate (Hz), in (0, 1e6].

    Raises
    ------
    ParameterError
        ``max_rate_hz`` outside (0, 1e6].
    """

    max_rate_hz: float = 500.0
    _tail: np.ndarray | None = field(default=None, repr=False)
    _tail_start_ns: int = 0
    _next_index: int = -1
    _format: tuple[Any, ...] = ()

    def __post_init__(self) -> None:
        self.max_rate_hz = check_range("max_rate_hz", self.max_rate_hz, 0.0, 1e6, lo_open=True)

    def factor(self, sample_rate_hz: float) -> int:
        """Samples averaged per output sample at ``sample_rate_hz`` (Hz)."""
        return max(1, math.ceil(sample_rate_hz / self.max_rate_hz - 1e-9))

    def push(self, block: VibrationBlock) -> list[tuple[int, dict[str, Any]]]:
        """``[(stamp_ns, {channel: value, ...})]`` for the output samples ``block`` completes."""
        fs = block.sample_rate_hz
        fmt = (fs, block.channel_names, block.unit)
        samples = np.asarray(block.samples, dtype=np.float64)
        start_ns = int(block.stamp_ns)
        if (self._tail is not None and fmt == self._format
                and block.first_sample_index == self._next_index):
            samples = np.concatenate([self._tail, samples], axis=1)
            start_ns = self._tail_start_ns
        self._format = fmt
        self._next_index = block.first_sample_index + block.n_samples
        k = self.factor(fs)
        n_out = samples.shape[1] // k
        used = n_out * k
        self._tail = samples[:, used:] if used < samples.shape[1] else None
        self._tail_start_ns = start_ns + int(round(used * 1e9 / fs))
        if n_out == 0:
            return []
        means = samples[:, :used].reshape(samples.shape[0], n_out, k).mean(axis=2)
        offsets = np.round((np.arange(n_out) * k + (k - 1) / 2.0) * 1e9 / fs).astype(np.int64)
        stamps = [start_ns + int(o) for o in offsets]  # int: 1e18 ns has no float ns
        columns = [_finite_list(row) for row in means]
        names = block.channel_names
        return [(stamps[i], {name: col[i] for name, col in zip(names, columns,
                                                                          strict=True)})
                for i in range(n_out)]


def defect_lines(bearing: str, shaft_hz: float) -> dict[str, float]:
    """Kinematic line frequencies (Hz) by key (:data:`LINE_LABELS`) at ``shaft_hz``.

    ``bearing`` is a preset name (``FaultReport.bearing``); an unknown name (a custom
    geometry) gives the 1X line only. A non-positive or non-finite speed gives none.
    """
    if not (math.isfinite(shaft_hz) and shaft_hz > 0):
        return {}
    lines = {"shaft_1x": float(shaft_hz)}
    from rotorcm.bearings import load_preset

    try:
        f = load_preset(bearing).frequencies(shaft_hz)
    except PresetError:
        return lines
    lines.update({"vc": f.vc_hz, "bpfo": f.bpfo_hz, "bpfi": f.bpfi_hz})
    return lines


def spectrum_record(msg: Any, lines: dict[str, float] | None = None, *,
                    max_frequency_hz: float = 0.0) -> dict[str, Any]:
    """XY record of a ``rotorcm_msgs/msg/Spectrum`` (rosbags or rclpy message object).

    Parameters
    ----------
    msg : Spectrum
        The analyzer's spectrum: ``amplitudes[c * bins + k]`` at ``f0 + k * df``.
    lines : dict of str to float, optional
        Line frequencies (Hz) by key; each becomes a stem array on the same axis
        (zero except the bin nearest the line, which holds the spectrum's maximum), so
        the Plot panel draws it as a labelled vertical line over the spectrum.
    max_frequency_hz : float
        Crop the axis at this frequency (Hz); 0 = the whole spectrum.

    Returns
    -------
    dict
        ``frequency_hz`` (list), ``amplitude`` ({channel: list}), ``max_over_channels``
        (list: the largest channel per bin, for any channel set), ``lines`` ({key: list}),
        ``line_frequencies_hz``, ``kind``, ``amplitude_unit``, ``axis_unit``, ``band_hz``,
        ``stamp_ns``.
    """
    names = list(msg.channel_names)
    bins = int(msg.bins_per_channel)
    amps = np.asarray(msg.amplitudes, dtype=np.float64)
    if bins <= 0 or amps.size != bins * len(names):
        amps, bins = np.zeros((len(names), 0)), 0
    else:
        amps = amps.reshape(len(names), bins)
    freq = float(msg.f0) + float(msg.df) * np.arange(bins)
    if max_frequency_hz > 0:
        keep = freq <= max_frequency_hz
        freq, amps = freq[keep], amps[:, keep]
    top = float(np.nanmax(amps)) if amps.size and np.isfinite(amps).any() else 0.0
    stems: dict[str, list[float | None]] = {}
    placed: dict[str, float] = {}
    for label, f_hz in (lines or {}).items():
        stem = np.zeros(freq.size)
        if freq.size and freq[0] <= f_hz <= freq[-1]:
            stem[int(np.argmin(np.abs(freq - f_hz)))] = top
            placed[label] = float(f_hz)
        stems[label] = _finite_list(stem)
    return {
        "stamp_ns": _stamp_ns(msg),
        "kind": _KINDS.get(int(msg.kind), str(int(msg.kind))),
        "axis_unit": str(msg.axis_unit),
        "amplitude_unit": str(msg.amplitude_unit),
        "band_hz": [float(msg.band_low_hz), float(msg.band_high_hz)],
        "frequency_hz": _finite_list(freq),
        "amplitude": {name: _finite_list(row) for name, row in zip(names, amps, strict=True)},
        "max_over_channels": _finite_list(amps.max(axis=0) if len(names) else freq * 0.0),
        "lines": stems,
        "line_frequencies_hz": placed,
    }


def poincare_record(msg: Any) -> dict[str, Any]:
    """Scatter record of a ``rotorcm_msgs/msg/PoincareSection``: ``x``/``y`` are its first two
    coordinates (``x_name``/``y_name``), ``coordinates`` holds every one by name."""
    names = list(msg.coordinate_names)
    pts = np.asarray(msg.points, dtype=np.float64)
    n = int(msg.point_count)
    if not names or pts.size != n * len(names):
        pts = np.zeros((0, max(len(names), 1)))
    else:
        pts = pts.reshape(n, len(names))
    coords = {name: _finite_list(pts[:, j]) for j, name in enumerate(names)}
    x_name = names[0] if names else ""
    y_name = names[1] if len(names) > 1 else x_name
    return {
        "stamp_ns": _stamp_ns(msg),
        "x_name": x_name,
        "y_name": y_name,
        "x": coords.get(x_name, []),
        "y": coords.get(y_name, []),
        "coordinates": coords,
        "unit": str(msg.unit),
        "period_s": float(msg.period_s),
        "motion_type": str(msg.motion_type),
    }


def report_record(msg: Any) -> dict[str, Any]:
    """Text record of a ``rotorcm_msgs/msg/FaultReport``: ``text`` is one line ("healthy" or
    the hypotheses with confidence and severity, most likely first)."""
    hyps = [{"fault_type": str(h.fault_type), "confidence": float(h.confidence),
             "severity": float(h.severity), "evidence": str(h.evidence)}
            for h in msg.hypotheses]
    verdict = "; ".join(f"{h['fault_type']} (confidence {h['confidence']:.2f}, severity "
                        f"{h['severity']:.2f})" for h in hyps) or "healthy"
    motion = f", motion {msg.motion_type}" if msg.motion_type else ""
    text = (f"{msg.machine_id}: {verdict} — shaft {float(msg.shaft_hz):.2f} Hz, "
            f"VC {float(msg.vc_hz):.2f} Hz, bearing {msg.bearing}{motion}")
    return {
        "stamp_ns": _stamp_ns(msg),
        "text": text,
        "machine_id": str(msg.machine_id),
        "bearing": str(msg.bearing),
        "shaft_hz": float(msg.shaft_hz),
        "vc_hz": float(msg.vc_hz),
        "motion_type": str(msg.motion_type),
        "hypotheses": hyps,
        "top_fault": hyps[0]["fault_type"] if hyps else "healthy",
    }


def _stamp_ns(msg: Any) -> int:
    stamp = msg.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(getattr(stamp, "nanosec", 0))
