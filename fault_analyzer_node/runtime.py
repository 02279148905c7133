"""The analyzer node's state and threads as a core object (no rclpy; the clock is injected).

:class:`AnalyzerRuntime` holds what ``fault_analyzer_node``'s ROS shell only wires: the
:class:`~fault_analyzer_node.live.LiveAnalyzer` built from a parameter set, the VC baseline
cache and its background :class:`~fault_analyzer_node.baseline_loader.BaselineLoader`, the
excitation buffer of the identification service, the handling of received chunks (decode,
skip with a throttled warning, buffer), the analysis worker and the diagnostics thread.
Times come from an injected :data:`rotorcm.clock.Clock` (monotonic seconds), so the status
(STALE after ``stale_timeout_s``), the throttled warnings and one turn of either thread
(:meth:`AnalyzerRuntime.publish_status_once`, :meth:`AnalyzerRuntime.analyse_once`) are
tested without spinning or sleeping, as diagnostic_updater tasks are.

The diagnostics thread publishes every ``diagnostics_period_s`` of *wall* time: under
``use_sim_time`` node timers stop with ``/clock``, but STALE must still be published (and a
steady-clock rclpy timer stalls the executor in rclpy 7.1.6, so no timer is used for it).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, Protocol

from fault_analyzer_node._input import channel_list
from fault_analyzer_node.analysis import AnalyzerConfig
from fault_analyzer_node.baseline_loader import BaselineLoader, resolve_baseline_path
from fault_analyzer_node.calibration import default_calibration
from fault_analyzer_node.excitation_buffer import ExcitationBuffer
from fault_analyzer_node.fit_worker import (
    DEFAULT_MAX_FITTED,
    NO_FORWARD_MODEL,
    FitJob,
    FitResult,
    FitState,
    FitWorker,
    ForwardModel,
    size_text,
    window_note,
)
from fault_analyzer_node.live import LiveAnalyzer, StepOutcome, WindowResult
from fault_analyzer_node.node_params import baseline_key, check_analyzer_params
from fault_analyzer_node.offline import baseline_from_bag
from fault_analyzer_node.trend_sink import severity_from_params
from fault_analyzer_node.unbalance import RotorModel
from fault_analyzer_node.vc_baseline import VcBaseline
from rotorcm.bearing_catalog import load_bearing
from rotorcm.bearings import BearingGeometry, load_preset_table
from rotorcm.clock import Clock
from rotorcm.errors import NotAvailableError, ParameterError, RotorcmError
from rotorcm.health import HealthPolicy, Level, Status
from rotorcm.messages import decode_block, decode_shaft
from rotorcm.signals import Quantity
from rotorcm.window_buffer import Event, PushResult

__all__ = ["SKIP_LOG_EVERY_S", "AnalyzerRuntime", "Log", "Throttle", "build_live"]

#: least time between two warnings of one kind about skipped input (s)
SKIP_LOG_EVERY_S = 5.0
#: least time between two logs of one diagnosis note (s)
NOTE_LOG_EVERY_S = 30.0
#: how long the analysis worker waits for a due window before checking for a stop (s)
WORKER_POLL_S = 0.1


class Log(Protocol):
    """What the runtime logs through (an rclpy logger or a :class:`logging.Logger`)."""

    def info(self, message: str) -> Any: ...
    def warning(self, message: str) -> Any: ...
    def error(self, message: str) -> Any: ...


class Throttle:
    """At most one message per key every ``period_s`` of the injected clock.

    Parameters
    ----------
    clock : Clock
        Monotonic clock (s).
    """

    def __init__(self, clock: Clock) -> None:
        self._clock = clock
        self._last: dict[str, float] = {}
        self._lock = threading.Lock()

    def allow(self, key: str, period_s: float) -> bool:
        """True for the first call of ``key`` and then once ``period_s`` (s) has passed."""
        now = self._clock()
        with self._lock:
            last = self._last.get(key)
            if last is not None and now - last < period_s:
                return False
            self._last[key] = now
            return True


def _bearing(p: dict[str, Any]) -> BearingGeometry:
    if p["n_balls"]:
        return BearingGeometry.from_ball_and_pitch(
            n_balls=p["n_balls"], ball_diameter_m=p["ball_diameter_m"],
            pitch_diameter_m=p["pitch_diameter_m"], contact_angle_rad=p["contact_angle_rad"],
            name=p["bearing_id"] or "custom")
    return load_bearing(p["bearing"])  # preset, catalogue designation or TOML file


def _config(p: dict[str, Any]) -> AnalyzerConfig:
    rotor = (RotorModel.from_mapping(load_preset_table(p["rotor_model"]).get("rotor", {}))
             if p["rotor_model"] else None)
    return AnalyzerConfig(window_s=min(p["spectrum_segment_s"], p["window_s"]),
                          fluid_film=p["fluid_film"],
                          journal_channels=channel_list(p["journal_channels"]),
                          rotor=rotor, unbalance_alarm_m=p["unbalance_alarm_m"],
                          severity=severity_from_params(p),
                          calibration=(default_calibration()
                                       if p.get("confidence_calibration", True) else None))


def build_live(p: dict[str, Any], baseline: VcBaseline | None = None) -> LiveAnalyzer:
    """The :class:`LiveAnalyzer` of the analyzer parameter set ``p`` (ROS name -> value).

    Raises
    ------
    ParameterError
        A value or a combination of values the core refuses (named).
    RotorcmError
        Unknown preset or rotor model.
    """
    check_analyzer_params(p)
    return LiveAnalyzer(
        bearing=_bearing(p), window_s=p["window_s"], hop_s=p["hop_s"], config=_config(p),
        shaft_speed_hz=p["shaft_speed_rpm"] / 60.0, channel=p["channel"],
        policy=HealthPolicy(p["warn_confidence"], p["confirm_confidence"]),
        stale_timeout_s=p["stale_timeout_s"], baseline=baseline,
        confirm_windows=p["confirm_windows"])


class AnalyzerRuntime:
    """Analyzer state and threads between the ROS callbacks and :class:`LiveAnalyzer`.

    Parameters
    ----------
    params : dict
        The node's parameter set (every name of
        :data:`fault_analyzer_node.node_params.SPECS`).
    log : Log
        Logger (the node's).
    publish_results : callable(WindowResult)
        Publishes the outputs of an analysed window (the node's publishers).
    publish_status : callable(Status)
        Publishes one diagnostic status (the node's ``/diagnostics``).
    clock : Clock
        Monotonic clock (s) of the input times, the status and the throttling.
    startup_baseline : str, optional
        The ``baseline_bag`` given at start-up, the one path accepted outside
        ``baseline_dir`` (default: ``params["baseline_bag"]``).
    keep_running : callable() -> bool
        False once the ROS context is shut down: the threads then end quietly.
    forward_model : ForwardModel, optional
        The forward model of the fault-size fits (the application layer's simulator); None:
        every fit is skipped with :data:`~fault_analyzer_node.fit_worker.NO_FORWARD_MODEL`.

    Raises
    ------
    ParameterError
        Parameters the core refuses, an unusable start-up baseline (it loads in place:
        the start-up ends with the reason), or a bad ``machine_file``.
    """

    def __init__(self, *, params: dict[str, Any], log: Log,
                 publish_results: Callable[[WindowResult], object],
                 publish_status: Callable[[Status], object], clock: Clock = time.monotonic,
                 startup_baseline: str | None = None,
                 keep_running: Callable[[], bool] = lambda: True,
                 forward_model: ForwardModel | None = None) -> None:
        self._clock, self._log = clock, log
        self._publish_results, self._publish_status = publish_results, publish_status
        self._keep_running = keep_running
        self._throttle = Throttle(clock)
        self._baseline_cache: tuple[tuple, VcBaseline] | None = None
        self._baseline_lock = threading.Lock()
        self._startup_baseline = (params["baseline_bag"] if startup_baseline is None
                                  else startup_baseline)
        self._loader: BaselineLoader | None = None  # start-up: the baseline loads in place
        self._p = dict(params)
        self._model = forward_model
        self._machine = self._load_machine(self._p)
        self.live = self.build(self._p)
        #: the newest fault-size fit and what of it is shown (issue 16)
        self.fits = FitState()
        self._fitter = (None if forward_model is None else
                        FitWorker(forward_model.fit, mode=forward_model.mode,
                                  timeout_s=lambda: float(self._p["fit_timeout_s"]),
                                  warm_up=forward_model.warm_up))
        if self._fitter is not None and self._machine is not None:
            self._fitter.prepare()  # the worker starts while the first window collects
        self._fit_source: WindowResult | None = None  # newest window with a verdict
        self._since_fit = 0  # windows with a verdict since the last live fit
        self._closing = False
        self._loader = BaselineLoader(on_loaded=self._baseline_loaded,
                                      on_failed=self._baseline_failed)
        self.excitation = ExcitationBuffer(
            capacity_s=self._p["identification_buffer_s"],
            response_channels=channel_list(  # type: ignore[arg-type]  # as configured
                self._p["identification_channels"])[:2])
        self._due = threading.Event()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []

    # ------------------------------------------------------------------ parameters
    @property
    def params(self) -> dict[str, Any]:
        """The accepted parameter set (a copy)."""
        return dict(self._p)

    @property
    def loader(self) -> BaselineLoader:
        """The background baseline loader."""
        assert self._loader is not None  # set at the end of construction
        return self._loader

    def build(self, p: dict[str, Any]) -> LiveAnalyzer:
        """:func:`build_live` with the VC baseline of ``p`` (cached, or loading).

        Raises
        ------
        ParameterError
            Refused values, a run-time ``baseline_bag`` outside ``baseline_dir``, or an
            unusable start-up baseline.
        """
        live = build_live(p)
        live.baseline = self._baseline(p, live.bearing, live.config)
        return live

    def reconfigure(self, changes: dict[str, Any]) -> None:
        """Apply an accepted run-time set: the analyzer is rebuilt and adopted (the window
        restarts only if the analysis changed, :meth:`LiveAnalyzer.adopt`).

        Raises
        ------
        RotorcmError
            The new set is refused (nothing changes).
        """
        new = dict(self._p, **changes)
        machine = (self._load_machine(new) if new["machine_file"] != self._p["machine_file"]
                   else self._machine)
        old_live = self.live
        self._swap(new, self.build(new))
        if machine is not self._machine:
            self._machine = machine
            self._reset_fits("machine_file changed")
            if machine is not None and self._fitter is not None:
                self._fitter.prepare()
        elif self.live is not old_live:
            self._reset_fits("analysis parameters changed")

    def _baseline(self, p: dict[str, Any], bearing: BearingGeometry,
                  config: AnalyzerConfig) -> VcBaseline | None:
        """VC baseline from ``baseline_bag`` (None when empty); reused while unchanged.

        At start-up it loads in place (an unusable bag ends the start-up with the reason).
        At run time the path must lie under ``baseline_dir`` (the start-up value excepted)
        and the bag loads in the background (:class:`BaselineLoader`): the analysis runs
        without a baseline until it is swapped in (:meth:`_baseline_loaded`)."""
        path = p["baseline_bag"]
        if not path:
            return None
        key = baseline_key(p)
        with self._baseline_lock:
            cached = self._baseline_cache
            if cached is not None and cached[0] == key:
                return cached[1]
        if p["baseline_dir"] or path != self._startup_baseline:
            path = str(resolve_baseline_path(path, p["baseline_dir"]))
        if self._loader is None:
            base = self._load_baseline(path, p, bearing, config)
            self._baseline_cache = (key, base)
            return base
        self._loader.submit(key, lambda: self._load_baseline(path, p, bearing, config))
        self._log.info(f"loading the VC baseline {p['baseline_bag']!r} in the "
                       "background; analysing without one until it is loaded")
        return None

    def _load_baseline(self, path: str, p: dict[str, Any], bearing: BearingGeometry,
                       config: AnalyzerConfig) -> VcBaseline:
        topic = p["vibration_topic"]
        try:
            base, d = baseline_from_bag(path, bearing=bearing, config=config,
                                        topic=topic if topic.startswith("/") else f"/{topic}",
                                        channel=p["channel"] or None,
                                        shaft_hz=p["shaft_speed_rpm"] / 60.0 or None)
        except RotorcmError as exc:
            raise ParameterError("baseline_bag", p["baseline_bag"], f"a readable bag of a "
                                 f"healthy run with the VC line on {topic} ({exc})") from exc
        if not d.healthy:
            self._log.warning(f"baseline {path} is not healthy ({d.faults[0].type.value} "
                              f"{d.faults[0].confidence:.2f}); used all the same")
        self._log.info(f"VC baseline from {path}: {60 * base.shaft_hz:.0f} rpm, "
                       f"{sum(map(len, base.levels.values()))} lines on "
                       f"{len(base.levels)} channels")
        return base

    def _baseline_loaded(self, key: tuple, base: VcBaseline) -> None:
        """Loader callback: cache the baseline; swap it in if the parameters still ask for it."""
        with self._baseline_lock:
            self._baseline_cache = (key, base)
            if baseline_key(self._p) == key:
                self.live.baseline = base
                self._log.info("VC baseline swapped in")

    def _baseline_failed(self, key: tuple, exc: Exception) -> None:
        self._log.error(f"VC baseline not loaded: {exc}; analysing without a baseline")

    def _swap(self, p: dict[str, Any], live: LiveAnalyzer) -> None:
        """Install an accepted parameter set, with the baseline if it is already loaded."""
        with self._baseline_lock:
            cached = self._baseline_cache
            if p["baseline_bag"] and live.baseline is None and cached is not None \
                    and cached[0] == baseline_key(p):
                live.baseline = cached[1]
            self._p, self.live = p, self.live.adopt(live)

    # ------------------------------------------------------------------ input
    def _skip(self, what: str, exc: Exception) -> None:
        if self._throttle.allow(what, SKIP_LOG_EVERY_S):
            self._log.warning(f"{what} skipped: {exc}")

    def on_chunk(self, raw: bytes) -> PushResult | None:
        """A serialized ``VibrationChunk`` of the analysed stream, received now: buffered
        (and given to the identification buffer), or skipped with a throttled warning
        (None). A window restart is warned about (throttled); a due window wakes the
        worker."""
        try:
            block = decode_block(raw)
        except RotorcmError as exc:
            self._skip("vibration chunk", exc)
            return None
        if block.quantity is Quantity.DISPLACEMENT:
            try:
                self.excitation.push_response(block)
            except RotorcmError:
                pass  # the response channels are not in this stream: no identification
        try:
            res = self.live.push_block(block, self._clock())
        except RotorcmError as exc:
            self._skip("vibration chunk", exc)
            return None
        if res.reset or res.event is Event.NONFINITE:
            self._reset_fits(f"window restarted ({res.event.value})")
        if res.event is not Event.NONE and self._throttle.allow("restart", SKIP_LOG_EVERY_S):
            lost = f", {res.dropped_samples} samples" if res.dropped_samples else ""
            self._log.warning(f"{res.event.value}{lost}; analysis window restarted")
        if self.live.ready():
            self._due.set()
        return res

    def on_shaft(self, raw: bytes) -> None:
        """A serialized ``ShaftReference`` (a bad one is skipped with a throttled warning)."""
        try:
            self.live.push_shaft(decode_shaft(raw))
        except RotorcmError as exc:
            self._skip("shaft reference", exc)

    def on_companion(self, raw: bytes) -> None:
        """A chunk of a fusion topic: buffered beside the main stream (a bad one is skipped
        with a throttled warning)."""
        try:
            self.live.push_companion(decode_block(raw))
        except RotorcmError as exc:
            self._skip("fusion chunk", exc)

    def on_force(self, raw: bytes) -> None:
        """A chunk of ``excitation/force`` for the identification buffer."""
        try:
            self.excitation.push_force(decode_block(raw))
        except RotorcmError as exc:
            self._skip("force chunk", exc)

    def identify(self, *, mass_kg: float, window_s: float, stamp_ns: int) -> tuple[bytes, str]:
        """K, B and eigenvalues from the buffered stepped-sine force and response:
        ``(serialized BearingCoefficients, summary text)``.

        Raises
        ------
        RotorcmError
            Not enough excitation buffered, ill-posed, or a bad request (the reason).
        """
        latest = self.live.latest
        return self.excitation.identify(
            mass_kg=mass_kg or self._p["identification_mass_kg"], window_s=window_s,
            stamp_ns=stamp_ns, frame_id=self._p["machine_id"],
            shaft_speed_hz=latest.diagnosis.shaft_hz if latest else 0.0)

    # ------------------------------------------------------------------ status and analysis
    def status(self) -> Status:
        """The diagnostic status now (:meth:`LiveAnalyzer.status` at the clock's reading),
        with the fault size of the top hypothesis (:meth:`fit_values`)."""
        st = self.live.status(self._clock())
        values = self.fit_values(st)
        return Status(st.level, st.message, (*st.values, *values)) if values else st

    def publish_status_once(self) -> bool:
        """One turn of the diagnostics thread: publish the status now. False when
        publishing failed (the context is shut down): the thread ends."""
        status = self.status()
        try:
            self._publish_status(status)
        except Exception:  # context shut down under us: stop quietly
            return False
        return True

    def analyse_once(self) -> StepOutcome | None:
        """One turn of the analysis worker after a wake-up: analyse the due window and
        publish it (never raising, :meth:`LiveAnalyzer.run_step`), log the outcome (the
        traceback of an unexpected error type once, failures and notes throttled). None
        when the context shut down meanwhile (the worker ends)."""
        self._due.clear()
        out = self.live.run_step(self._publish_results)
        if out.result is not None:
            try:
                self._maybe_fit(out.result)
            except Exception as exc:  # a fit scheduling bug must not stop the analysis
                self.fits.skipped(f"fit not scheduled: {type(exc).__name__}: {exc}")
        if not self._keep_running():
            return None  # shut down under us (publishing failed for that reason)
        if out.trace:
            self._log.error(f"analysis failed (logged once):\n{out.trace}")
        if out.error:
            if self._throttle.allow("analysis failed", SKIP_LOG_EVERY_S):
                self._log.error(f"analysis failed: {out.error}")
        elif out.result is not None:
            for note in out.result.diagnosis.notes:
                if self._throttle.allow(f"note: {note}", NOTE_LOG_EVERY_S):
                    self._log.warning(note)
        return out

    # ------------------------------------------------------------------ fault-size fits
    def _load_machine(self, p: dict[str, Any]) -> object | None:
        """The machine model of ``p["machine_file"]`` (None when empty or without a forward
        model: the fit is then skipped with the reason).

        Raises
        ------
        ParameterError
            The forward model refuses the file (the reason).
        """
        path = p["machine_file"]
        if not path or self._model is None:
            return None
        try:
            return self._model.load_machine(path)
        except Exception as exc:  # a loader's own bug is a refusal too, never a crash
            why = str(exc) if isinstance(exc, RotorcmError) else f"{type(exc).__name__}: {exc}"
            raise ParameterError("machine_file", path, f"a machine file of `rotorcm "
                                 f"calibrate` ({why})") from exc

    def _reset_fits(self, why: str) -> None:
        self.fits.reset(why)
        self._fit_source, self._since_fit = None, 0

    def fit_unavailable(self) -> str:
        """Why no fit can run now ("" when one can): no forward model or no machine model."""
        if self._model is None or self._fitter is None:
            return NO_FORWARD_MODEL
        if self._machine is None:
            return ("no machine model: machine_file is empty (write one with `rotorcm "
                    "calibrate HEALTHY_BAG -o machine.toml`)")
        return ""

    def _job(self, r: WindowResult, max_fitted: int) -> FitJob:
        return FitJob(diagnosis=r.diagnosis, blocks=(r.window,), machine=self._machine,
                      max_fitted=max_fitted, window_end_ns=r.end_ns,
                      generation=self.fits.generation)

    def _fit_done(self, result: FitResult) -> None:
        """Worker callback: keep a current result, log a failure (throttled; not while
        closing)."""
        if not self.fits.accept(result) or self._closing:
            return
        if not result.ok and self._throttle.allow(f"fit: {result.note}", NOTE_LOG_EVERY_S):
            self._log.warning(f"fault-size fit of the window ending at "
                              f"{result.window_end_ns * 1e-9:.3f} s: {result.note}")

    def _maybe_fit(self, r: WindowResult) -> None:
        """After an analysed window: remember it when it has a verdict; every
        ``fit_every_windows`` such windows submit a fit when the worker is idle."""
        if not r.diagnosis.has_verdict:
            return
        self._fit_source = r
        every = int(self._p["fit_every_windows"])
        if every <= 0 or not r.diagnosis.faults:
            return
        self._since_fit += 1
        if self._since_fit < every:
            return
        if self.fit_unavailable():
            return  # the reason is shown (:meth:`no_fit_reason`)
        assert self._fitter is not None
        self._since_fit = 0
        if self._fitter.busy:
            return  # the previous fit still runs: this slot is skipped, not queued
        fut = self._fitter.submit(self._job(r, DEFAULT_MAX_FITTED))
        fut.add_done_callback(lambda f: self._fit_done(f.result()))

    def fit_now(self, *, max_hypotheses: int = 0, wait_s: float | None = None) -> FitResult:
        """Fit the newest window with a fault verdict now (the ``~/fit`` service).

        Parameters
        ----------
        max_hypotheses : int
            Hypotheses to fit, most confident first (0 = the default, 2).
        wait_s : float, optional
            Longest wait (s); default twice ``fit_timeout_s`` (a live fit may run first).

        Returns
        -------
        FitResult
            With at least one size (it is then shown in the reports too).

        Raises
        ------
        NotAvailableError
            No forward model, no machine model, no window with a verdict, a healthy
            verdict, or the fit gave no size (the reason).
        """
        why = self.fit_unavailable()
        if why:
            raise NotAvailableError(why)
        r, latest = self._fit_source, self.live.latest
        if r is None:
            if latest is None:
                raise NotAvailableError("no window analysed yet")
            reason = latest.diagnosis.no_verdict or "no verdict since the window restarted"
            raise NotAvailableError(f"no analysed window with a fault verdict ({reason})")
        if not r.diagnosis.faults:
            raise NotAvailableError("nothing to fit: the latest verdict is healthy (no "
                                    "fault hypothesis)")
        assert self._fitter is not None
        fut = self._fitter.submit(self._job(r, max_hypotheses or DEFAULT_MAX_FITTED))
        wait = 2.0 * float(self._p["fit_timeout_s"]) + 5.0 if wait_s is None else wait_s
        try:
            result = fut.result(timeout=wait)
        except TimeoutError:
            raise NotAvailableError(f"the fit did not finish within {wait:g} s") from None
        self._fit_done(result)
        if not result.ok:
            notes = "; ".join(f"{f.type}: {f.note}" for f in result.faults if f.note)
            raise NotAvailableError(result.note or notes or "nothing fitted")
        return result

    def report_faults(self, r: WindowResult) -> list[dict[str, Any]]:
        """The fault dicts of ``r``'s report with the size fields of the current fit
        (:meth:`FitState.annotate`; the reason there is none in ``size_note``), ordered by
        confidence x fit weight while a fit is shown."""
        return self.fits.annotate(r.diagnosis.as_dict()["faults"], r.end_ns,
                                  self.no_fit_reason(),
                                  [h.confidence for h in r.diagnosis.faults])

    def no_fit_reason(self) -> str:
        """Why no size is shown: no model, else what dropped the last fit (restart, parameter
        change, a failed fit), else the live fit is off or has not run yet."""
        return (self.fit_unavailable() or self.fits.reason
                or ("live fit off (fit_every_windows = 0; ~/fit fits on demand)"
                    if not self._p["fit_every_windows"] else "not fitted yet"))

    def fit_values(self, st: Status) -> list[tuple[str, str]]:
        """/diagnostics values of the fit of the current verdict's top hypothesis, the one
        the FaultReport lists first (ranked by confidence x fit weight while a fit is shown,
        :meth:`FitState.top`): ``fitted hypothesis``, ``estimated <parameter> (<unit>)``,
        ``fit misfit``, ``fit window`` and, for unbalance, ``balance quality (ISO
        21940-11)``; or ``fault size`` with the reason there is none. Nothing without a
        current verdict with a fault."""
        latest = self.live.latest
        if st.level in (Level.STALE, Level.OK) or latest is None or not latest.diagnosis.faults \
                or "previous verdict" in st.message:
            return []
        faults = latest.diagnosis.faults
        i, res = self.fits.top([h.type.value for h in faults], [h.confidence for h in faults])
        top = faults[i].type.value
        fit = None if res is None else next((f for f in res.faults if f.type == top), None)
        if res is None or fit is None or fit.size is None:
            why = fit.note if fit is not None and fit.note else self.no_fit_reason()
            return [("fault size", why)]
        key, text = size_text(fit.size)
        if key in {k for k, _ in st.values}:  # e.g. the force balance's eccentricity
            key = key.replace("estimated ", "fitted ", 1)
        out = [("fitted hypothesis", top), (key, text), ("fit misfit", f"{fit.misfit:.2f}"),
               ("fit window", window_note(res, latest.end_ns))]
        if fit.size.get("order") is not None:  # the fit may correct the order by one
            out.append(("fitted waviness order (lobes)", str(fit.size["order"])))
        if fit.balance:
            b = fit.balance
            out.append(("balance quality (ISO 21940-11)",
                        f"{b['grade']} (e·Ω = {b['g_mm_s']:.3g} mm/s, e = "
                        f"{b['eccentricity_m'] * 1e6:.3g} µm, from the {b['source']})"))
        return out

    def _status_loop(self, stop: threading.Event) -> None:
        while not stop.wait(self._p["diagnostics_period_s"]):
            if not self.publish_status_once():
                return

    def _analysis_loop(self, stop: threading.Event) -> None:
        """Analyse due windows off the receive path (a slow window skips, never drops input).
        Never dies: a failure is the status ERROR "analysis failed: …"."""
        while not stop.is_set():
            try:
                if not self._due.wait(WORKER_POLL_S):
                    continue
                if self.analyse_once() is None:
                    return
            except Exception:  # logging itself failed: the worker goes on
                if not self._keep_running():
                    return

    @property
    def running(self) -> bool:
        """True while the analysis worker and the diagnostics thread run."""
        return bool(self._threads) and all(t.is_alive() for t in self._threads)

    @property
    def worker(self) -> threading.Thread | None:
        """The analysis worker thread (None when stopped)."""
        return self._threads[1] if self._threads else None

    def start(self) -> None:
        """Start the diagnostics thread and the analysis worker (no-op when running)."""
        if self._threads:
            return
        self._stop = stop = threading.Event()
        self._threads = [
            threading.Thread(target=self._status_loop, args=(stop,), daemon=True,
                             name="diagnostics"),
            threading.Thread(target=self._analysis_loop, args=(stop,), daemon=True,
                             name="analysis")]
        for thread in self._threads:
            thread.start()

    def stop(self, timeout_s: float = 30.0) -> None:
        """Stop both threads; returns once they ended (a window in analysis finishes
        first, within ``timeout_s``), so nothing is published after it."""
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=timeout_s)
        self._threads = []

    def close(self) -> None:
        """Stop the threads, the baseline loader and the fit worker."""
        self._closing = True
        self.stop()
        self.loader.close()
        if self._fitter is not None:
            self._fitter.close()
