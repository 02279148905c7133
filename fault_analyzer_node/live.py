"""Streaming wrapper of the analyzer core for the live node (no rclpy).

:class:`LiveAnalyzer` buffers incoming vibration blocks and shaft references in a
:class:`rotorcm.window_buffer.WindowBuffer`, runs :func:`fault_analyzer_node.analysis.analyze`
on every full window (``window_s`` long, every ``hop_s``), and maps what it knows to a
diagnostic status by a clock the caller passes in (so tests inject time):

- STALE: no input for ``stale_timeout_s``, or no verdict yet (collecting the first window);
- ERROR "sensor fault: …": the newest blocks are non-finite, or the newest window failed the
  sensor checks (:mod:`~fault_analyzer_node.sensor_health`: non-finite, flat, clipped,
  held samples, and the stream's stamps against the declared rate and repeated format
  changes; samples lost in gaps restart the window instead, see below);
- ERROR "analysis failed: …": analysing the newest window raised (any exception; the
  worker never dies, :meth:`LiveAnalyzer.run_step`); cleared by the next analysed window;
- WARN "no fault verdict: …": the window is too short for a verdict;
- else the status of the last verdict (:func:`rotorcm.health.status_from_diagnosis`). After
  a window restart (gap, looping bag, format change, NaN block, a parameter change that
  changes the analysis) that verdict keeps its level but is marked "previous verdict;
  re-evaluating" until a new one exists.
"""

from __future__ import annotations

import math
import threading
import traceback
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass

from fault_analyzer_node.analysis import AnalyzerConfig, Diagnosis, analyze
from fault_analyzer_node.keyphasor import fill_keyphasor_gaps
from fault_analyzer_node.poincare import PoincareSection, poincare_section
from fault_analyzer_node.sensor_health import (
    Problem,
    SensorHealth,
    SensorProblem,
    check_rates,
)
from fault_analyzer_node.vc_baseline import VcBaseline
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import RotorcmError, SignalError
from rotorcm.health import (
    HealthPolicy,
    Status,
    analysis_failed_status,
    collecting_status,
    level_values,
    no_verdict_status,
    pending_confirmation_status,
    previous_verdict_status,
    sensor_fault_status,
    stale_status,
    status_from_diagnosis,
)
from rotorcm.messages import check_sample_rate
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.validation import check_int, check_range
from rotorcm.window_buffer import Event, PushResult, WindowBuffer

__all__ = ["LiveAnalyzer", "StepOutcome", "WindowResult"]

#: blocks remembered for the stream checks (sample rate from stamps, lost samples)
STREAM_BLOCKS = 256
#: format changes (rate, channels, unit) within this many windows that make a sensor fault
FORMAT_CHANGES_MAX = 2


@dataclass(frozen=True, slots=True)
class WindowResult:
    """Diagnosis of one window plus what the node publishes beside it."""

    diagnosis: Diagnosis
    window: VibrationBlock
    section: PoincareSection | None
    end_ns: int

    @property
    def outputs(self) -> tuple[str, ...]:
        """Outputs to publish (names of :func:`~fault_analyzer_node.outputs.window_messages`):
        none when nothing was analysed (sensor fault), no fault report without a verdict (an
        empty hypothesis list would read "healthy")."""
        if "amplitude" not in self.diagnosis.spectra:
            return ()
        if not self.diagnosis.has_verdict:
            return ("spectrum", "envelope", "poincare")
        return ("spectrum", "envelope", "poincare", "report")


@dataclass(frozen=True, slots=True)
class StepOutcome:
    """What :meth:`LiveAnalyzer.run_step` did.

    Attributes
    ----------
    result : WindowResult or None
        The analysed window (None when none was due or the analysis failed).
    error : str
        ``""``, or why the analysis failed (also the status until the next window).
    trace : str
        Traceback of an unexpected (non-RotorcmError) failure, the first time its type is
        seen ("" otherwise): log it once.
    """

    result: WindowResult | None = None
    error: str = ""
    trace: str = ""


@dataclass(frozen=True, slots=True)
class _Settings:
    """Everything that changes the analysis of a window (a change restarts the window)."""

    bearing: BearingGeometry
    window_s: float
    hop_s: float
    config: AnalyzerConfig
    shaft_speed_hz: float
    channel: str | None
    baseline: VcBaseline | None


def _check_block(block: VibrationBlock) -> None:
    """SignalError for a block without channels or samples or with an unsupported rate."""
    if not block.channel_names or block.n_samples == 0:
        msg = f"block holds no data ({len(block.channel_names)} x {block.n_samples})"
        raise SignalError(msg)
    check_sample_rate(block.sample_rate_hz)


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
    confirm_windows : int
        A fault is ERROR ("confirmed") only after it has been the confirmed top hypothesis
        of this many consecutive windows; until then WARN "awaiting confirmation". A
        window restart (gap, loop, NaN, parameter change) starts the count afresh.
    """

    def __init__(self, *, bearing: BearingGeometry, window_s: float, hop_s: float,
                 config: AnalyzerConfig | None = None, shaft_speed_hz: float = 0.0,
                 channel: str = "", policy: HealthPolicy | None = None,
                 stale_timeout_s: float = 5.0, baseline: VcBaseline | None = None,
                 confirm_windows: int = 3) -> None:
        self.bearing = bearing
        self.buffer = WindowBuffer(window_s=window_s, hop_s=hop_s)
        self.config = config or AnalyzerConfig()
        self.shaft_speed_hz = check_range("shaft_speed_hz", shaft_speed_hz, 0.0, 1e4)
        self.channel = channel or None
        self.policy = policy or HealthPolicy()
        self.stale_timeout_s = check_range("stale_timeout_s", stale_timeout_s, 0.0, 3600.0,
                                           lo_open=True)
        self.baseline = baseline
        self.confirm_windows = check_int("confirm_windows", confirm_windows, 1, 1000)
        self._streak: tuple[str, int] = ("", 0)  # confirmed top type, consecutive windows
        #: newest analysed window (with or without a verdict)
        self.latest: WindowResult | None = None
        self.last_input_s: float | None = None
        self.last_valid_input_s: float | None = None
        self._lock = threading.Lock()  # push_* (receive thread) vs step (analysis thread)
        #: how often each buffer event (gap, loop, format change, NaN) happened
        self.event_counts: Counter[str] = Counter()
        self.blocks_received = 0
        self.failure = ""  # why the newest analysis failed ("" = it did not)
        self.failures = 0
        self._seen_errors: set[str] = set()
        self._nonfinite = False  # the newest block held NaN/Inf
        self._verdict: WindowResult | None = None  # newest window with a fault verdict
        self._verdict_s: float | None = None
        self._restarted = ""  # why the window restarted since that verdict ("" = it did not)
        self._blocks: deque[tuple[int, int, int, float]] = deque(maxlen=STREAM_BLOCKS)
        #: other quantities of the same machine (e.g. acceleration beside displacement),
        #: analysed with each window of the main stream (fused, as rotorcm analyze does)
        self._companions: dict[Quantity, WindowBuffer] = {}
        self._format_changes: deque[float] = deque(maxlen=16)

    # ------------------------------------------------------------------ settings
    @property
    def settings(self) -> _Settings:
        """The settings that determine the analysis (compared by :meth:`adopt`)."""
        return _Settings(self.bearing, self.buffer.window_s, self.buffer.hop_s, self.config,
                         self.shaft_speed_hz, self.channel, self.baseline)

    def adopt(self, new: LiveAnalyzer) -> LiveAnalyzer:
        """The analyzer to use after a parameter change that built ``new``.

        When the analysis settings are unchanged (e.g. ``window_s`` set to its current
        value, or only the status thresholds changed) this analyzer is kept with ``new``'s
        policy and stale timeout: no window restart. Otherwise ``new`` is returned, carrying
        the input times and the last verdict, marked as previous (re-evaluating).
        """
        if new.settings == self.settings:
            self.policy, self.stale_timeout_s = new.policy, new.stale_timeout_s
            self.confirm_windows = new.confirm_windows
            return self
        new.last_input_s, new.last_valid_input_s = self.last_input_s, self.last_valid_input_s
        new.event_counts, new.blocks_received = self.event_counts, self.blocks_received
        new._nonfinite = self._nonfinite
        new._verdict, new._verdict_s = self._verdict, self._verdict_s
        new._restarted = "analysis parameters changed" if self._verdict is not None else ""
        return new

    # ------------------------------------------------------------------ input
    def push_block(self, block: VibrationBlock, now_s: float) -> PushResult:
        """Buffer one block received at monotonic time ``now_s`` (s).

        Raises
        ------
        SignalError
            A block without channels or samples, or a sample rate outside
            :data:`rotorcm.messages.SAMPLE_RATE_RANGE_HZ` (the buffer is left unchanged).
        """
        _check_block(block)
        with self._lock:
            self.last_input_s = now_s
            result = self.buffer.push(block)
            self.blocks_received += 1
            self._nonfinite = result.event is Event.NONFINITE
            if not self._nonfinite:
                self.last_valid_input_s = now_s
            if result.event is not Event.NONE:
                self.event_counts[result.event.name] += 1
            if result.event in (Event.FORMAT, Event.BACKWARD):
                self._blocks.clear()  # a new stream: its rate and indexes start afresh
            if result.event is Event.FORMAT:
                self._format_changes.append(now_s)
            if result.reset or result.event is Event.NONFINITE:
                self._restart(result.event.value)
            if not self._nonfinite and result.event is not Event.OVERLAP:
                self._blocks.append((block.stamp_ns, block.first_sample_index,
                                     block.n_samples, block.sample_rate_hz))
        return result

    def push_companion(self, block: VibrationBlock) -> PushResult:
        """Buffer a block of another sensor quantity of the machine (its own window ring);
        each window of the main stream is analysed together with the companions' windows
        that end within ``hop_s`` of it. Non-finite or discontinuous input restarts that
        companion's ring only.

        Raises
        ------
        SignalError
            A block without data, a rate outside the supported range, or the quantity of
            the main stream.
        """
        _check_block(block)
        with self._lock:
            main = self.buffer.template
            if main is not None and main.quantity is block.quantity:
                msg = (f"a companion stream of the main stream's quantity "
                       f"{block.quantity.name.lower()}")
                raise SignalError(msg)
            ring = self._companions.get(block.quantity)
            if ring is None:
                ring = self._companions[block.quantity] = WindowBuffer(
                    window_s=self.buffer.window_s, hop_s=self.buffer.hop_s)
            return ring.push(block)

    def _companion_windows(self, main: VibrationBlock) -> list[VibrationBlock]:
        """Full companion windows that end within ``hop_s`` of ``main`` (lock held)."""
        end = main.stamp_ns + round(main.duration_s * 1e9)
        out = []
        for ring in self._companions.values():
            if not ring.fs or ring.buffered_s + 1e-9 < ring.window_s:
                continue
            block = ring.window()[0]
            if abs(block.stamp_ns + round(block.duration_s * 1e9) - end) <= \
                    self.buffer.hop_s * 1e9:
                out.append(block)
        return out

    def push_shaft(self, ref: ShaftReference) -> None:
        """Buffer a shaft reference."""
        with self._lock:
            self.buffer.push_shaft(ref)

    def _restart(self, why: str) -> None:
        """The window restarted: the last verdict is no longer current, and a confirmation
        starts afresh."""
        self._streak = ("", 0)
        if self._verdict is not None:
            self._restarted = f"window restarted ({why})"

    def ready(self) -> bool:
        """True when a window is due."""
        with self._lock:
            return self.buffer.ready()

    def _stream_health(self, now_s: float | None) -> SensorHealth:
        """Stream checks over the remembered blocks (call with the lock held)."""
        if not self._blocks:
            return SensorHealth()
        stamps, index, count, rate = zip(*self._blocks, strict=True)
        # lost samples (gaps) are not counted here: every window is contiguous (a gap
        # restarts it, shown in the status), unlike a bag read offline (check_gaps)
        health = check_rates(stamps, index, count, rate, limits=self.config.sensor)
        horizon = 10.0 * self.buffer.window_s
        recent = [t for t in self._format_changes if now_s is None or now_s - t <= horizon]
        if len(recent) >= FORMAT_CHANGES_MAX:
            health += SensorHealth((SensorProblem(
                Problem.SAMPLE_RATE, "", f"rate, channels or unit changed {len(recent)} "
                f"times within {horizon:g} s"),))
        return health

    # ------------------------------------------------------------------ analysis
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
            companions = self._companion_windows(block)
            stream = self._stream_health(self.last_input_s)
            now_s = self.last_input_s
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
        diag = analyze([block, *companions] if companions else block, bearing=self.bearing,
                       shaft=ref, shaft_hz=shaft_hz,
                       config=self.config, channel=self.channel, baseline=self.baseline,
                       stream_health=stream)
        section = None
        if diag.spectra:
            kp_s = (fill_keyphasor_gaps((kp_ns - block.stamp_ns) * 1e-9)
                    if kp_ns.size >= 2 and shaft_hz is None else None)
            try:
                section = poincare_section(block.samples, block.sample_rate_hz,
                                           keyphasor_s=kp_s,
                                           period_s=None if kp_s is not None
                                           else 1 / diag.shaft_hz)
            except SignalError:
                section = None
        end = block.stamp_ns + int(round(block.duration_s * 1e9))
        result = WindowResult(diag, block, section, end)
        with self._lock:
            self.latest = result
            self.failure = ""
            if diag.has_verdict:
                self._verdict, self._verdict_s, self._restarted = result, now_s, ""
                self._streak = self._confirmation(diag)
        return result

    def run_step(self, publish: Callable[[WindowResult], object] | None = None) -> StepOutcome:
        """:meth:`step`, then ``publish(result)``, never raising: any exception becomes the
        status ERROR "analysis failed: …" until the next analysed window (a worker thread
        must not die)."""
        try:
            result = self.step()
            if result is not None and publish is not None:
                publish(result)
            return StepOutcome(result)
        except Exception as exc:  # the worker must survive any bug or input
            expected = isinstance(exc, RotorcmError)
            reason = str(exc) if expected else f"{type(exc).__name__}: {exc}"
            key = type(exc).__qualname__
            trace = ""
            if not expected and key not in self._seen_errors:
                self._seen_errors.add(key)
                trace = traceback.format_exc()
            with self._lock:
                self.failure = reason
                self.failures += 1
            return StepOutcome(None, reason, trace)

    def _confirmation(self, diag) -> tuple[str, int]:
        """The streak after a window's verdict: its top fault at the confirm confidence
        extends the count of the same fault, anything else resets it."""
        top = diag.faults[0] if diag.faults else None
        if top is None or top.confidence < self.policy.confirm_confidence:
            return ("", 0)
        kind, count = self._streak
        return (top.type.value, count + 1 if kind == top.type.value else 1)

    # ------------------------------------------------------------------ status
    def status(self, now_s: float) -> Status:
        """Diagnostic status at monotonic time ``now_s`` (see the module docstring)."""
        with self._lock:
            last, valid = self.last_input_s, self.last_valid_input_s
            nonfinite, failure, latest = self._nonfinite, self.failure, self.latest
            verdict, verdict_s, restarted = self._verdict, self._verdict_s, self._restarted
            streak = self._streak[1]
            buffered = self.buffer.buffered_s
        age = None if last is None else now_s - last
        if age is None or age > self.stale_timeout_s:
            return stale_status(age, self.stale_timeout_s)
        previous: tuple[tuple[str, str], ...] = ()
        if verdict is not None:
            old = status_from_diagnosis(verdict.diagnosis.as_json(), self.policy)
            previous = (("previous verdict", old.message),)
        if nonfinite:
            since = ("never" if valid is None else f"{now_s - valid:.1f} s ago")
            return sensor_fault_status(f"sensor fault: non-finite samples (NaN/Inf; last "
                                       f"valid input {since})", previous)
        if failure:
            return analysis_failed_status(failure, previous)
        if latest is not None and not latest.diagnosis.sensor.ok:
            return sensor_fault_status(latest.diagnosis.sensor.message, previous)
        if latest is not None and not latest.diagnosis.has_verdict and not restarted:
            st = no_verdict_status(latest.diagnosis.no_verdict)
            # the overall levels and ISO zone hold without a fault verdict (issue 19)
            return Status(st.level, st.message,
                          (*st.values, *level_values(latest.diagnosis.as_dict())))
        if verdict is None:
            return collecting_status(buffered, self.buffer.window_s)
        current = status_from_diagnosis(verdict.diagnosis.as_json(), self.policy)
        if restarted:
            return previous_verdict_status(current, restarted,
                                           None if verdict_s is None else now_s - verdict_s)
        return pending_confirmation_status(current, streak, self.confirm_windows)
