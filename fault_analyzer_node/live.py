"""Streaming wrapper of the analyzer core for the live node (no rclpy).

:class:`LiveAnalyzer` buffers incoming vibration blocks and shaft references in a
:class:`rotorcm.window_buffer.WindowBuffer`, runs :func:`fault_analyzer_node.analysis.analyze`
on every full window (``window_s`` long, every ``hop_s``), and maps the latest diagnosis
to a diagnostic status, STALE when no input arrived for ``stale_timeout_s`` (by a clock
the caller passes in, so tests inject time).
"""

from __future__ import annotations

import math
import threading
from collections import Counter
from dataclasses import dataclass

from fault_analyzer_node.analysis import AnalyzerConfig, Diagnosis, analyze
from fault_analyzer_node.keyphasor import fill_keyphasor_gaps
from fault_analyzer_node.poincare import PoincareSection, poincare_section
from fault_analyzer_node.vc_baseline import VcBaseline
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import SignalError
from rotorcm.health import HealthPolicy, Level, Status, stale_status, status_from_diagnosis
from rotorcm.signals import ShaftReference, VibrationBlock
from rotorcm.validation import check_range
from rotorcm.window_buffer import PushResult, WindowBuffer

__all__ = ["LiveAnalyzer", "WindowResult"]


@dataclass(frozen=True, slots=True)
class WindowResult:
    """Diagnosis of one window plus what the node publishes beside it."""

    diagnosis: Diagnosis
    window: VibrationBlock
    section: PoincareSection | None
    end_ns: int


class LiveAnalyzer:
    """Sliding-window analysis of a stream.

    Parameters
    ----------
    bearing : BearingGeometry
        Bearing of the monitored machine.
    window_s, hop_s : float
        Analysed window length and hop (s).
    config : AnalyzerConfig
        Analyzer settings (its ``window_s`` is the Welch segment length).
    shaft_speed_hz : float
        Fixed shaft speed (Hz) when there is no shaft reference; 0 = use the reference.
    channel : str
        Channel for the fault rules ("" = largest RMS).
    policy : HealthPolicy
        Status thresholds.
    stale_timeout_s : float
        Input age (s) after which the status is STALE.
    baseline : VcBaseline, optional
        VC levels of the healthy machine (outer-race waviness, docs/model.md §4.2).
    """

    def __init__(self, *, bearing: BearingGeometry, window_s: float, hop_s: float,
                 config: AnalyzerConfig | None = None, shaft_speed_hz: float = 0.0,
                 channel: str = "", policy: HealthPolicy | None = None,
                 stale_timeout_s: float = 5.0, baseline: VcBaseline | None = None) -> None:
        self.bearing = bearing
        self.buffer = WindowBuffer(window_s=window_s, hop_s=hop_s)
        self.config = config or AnalyzerConfig()
        self.shaft_speed_hz = check_range("shaft_speed_hz", shaft_speed_hz, 0.0, 1e4)
        self.channel = channel or None
        self.policy = policy or HealthPolicy()
        self.stale_timeout_s = check_range("stale_timeout_s", stale_timeout_s, 0.0, 3600.0,
                                           lo_open=True)
        self.baseline = baseline
        self.latest: WindowResult | None = None
        self.last_input_s: float | None = None
        self._lock = threading.Lock()  # push_* (receive thread) vs step (analysis thread)
        #: how often each buffer event (gap, loop, format change, NaN) happened
        self.event_counts: Counter[str] = Counter()
        self.blocks_received = 0

    def push_block(self, block: VibrationBlock, now_s: float) -> PushResult:
        """Buffer one block received at monotonic time ``now_s`` (s)."""
        self.last_input_s = now_s
        with self._lock:
            result = self.buffer.push(block)
        self.blocks_received += 1
        if result.event.name != "NONE":
            self.event_counts[result.event.name] += 1
        return result  # after a reset the last diagnosis stays the status until the next

    def push_shaft(self, ref: ShaftReference) -> None:
        """Buffer a shaft reference."""
        with self._lock:
            self.buffer.push_shaft(ref)

    def ready(self) -> bool:
        """True when a window is due."""
        with self._lock:
            return self.buffer.ready()

    def step(self) -> WindowResult | None:
        """Analyse the newest window if one is due; None otherwise.

        Raises
        ------
        SignalError
            The window cannot be analysed (no shaft speed, too few turns, unknown channel).
        """
        with self._lock:
            if not self.buffer.ready():
                return None
            block, kp_ns, speed = self.buffer.window()
        shaft_hz = self.shaft_speed_hz or None
        ref = None
        if shaft_hz is None:
            if kp_ns.size < 2 and not (speed > 0 and math.isfinite(speed)):
                msg = "no shaft speed: no shaft reference received and shaft_speed_rpm is 0"
                raise SignalError(msg)
            ref = ShaftReference(stamp_ns=block.stamp_ns, frame_id="", keyphasor_ns=kp_ns,
                                 first_revolution_index=0,
                                 shaft_speed_hz=speed if math.isfinite(speed) else 0.0,
                                 shaft_angle_rad=0.0, interval_s=block.duration_s)
        diag = analyze(block, bearing=self.bearing, shaft=ref, shaft_hz=shaft_hz,
                       config=self.config, channel=self.channel, baseline=self.baseline)
        kp_s = (fill_keyphasor_gaps((kp_ns - block.stamp_ns) * 1e-9)
                if kp_ns.size >= 2 and shaft_hz is None else None)
        try:
            section = poincare_section(block.samples, block.sample_rate_hz, keyphasor_s=kp_s,
                                       period_s=None if kp_s is not None else 1 / diag.shaft_hz)
        except SignalError:
            section = None
        end = block.stamp_ns + int(round(block.duration_s * 1e9))
        self.latest = WindowResult(diag, block, section, end)
        return self.latest

    def status(self, now_s: float) -> Status:
        """Diagnostic status at monotonic time ``now_s``: STALE, or from the latest diagnosis."""
        age = None if self.last_input_s is None else now_s - self.last_input_s
        if age is None or age > self.stale_timeout_s:
            return stale_status(age, self.stale_timeout_s)
        if self.latest is None:
            return Status(Level.OK, "collecting the first window",
                          (("buffered (s)", f"{self.buffer.buffered_s:.1f}"),))
        return status_from_diagnosis(self.latest.diagnosis.as_dict(), self.policy)

