"""``fault_analyzer_node``: diagnoses a vibration stream and reports on /diagnostics.

Thin ROS shell over :class:`fault_analyzer_node.live.LiveAnalyzer`: subscribes (sensor-data
QoS, raw CDR) to a vibration topic and the shaft reference, analyses sliding windows and
publishes the amplitude and envelope spectra, the Poincaré section, the fault report and a
``DiagnosticArray`` (as diagnostic_updater would: name ``<fully qualified node name>: bearing
<id>``, hardware id = machine id, by default the namespace) every ``diagnostics_period_s`` of
wall time; the status semantics (STALE, sensor fault, analysis failed, previous verdict)
are those of :class:`~fault_analyzer_node.live.LiveAnalyzer`. The analysis thread never dies:
a failing window becomes the status ERROR "analysis failed: …" and the next one is analysed.
"""

from __future__ import annotations

import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rotorcm_msgs.msg import (
    BearingCoefficients,
    FaultReport,
    PoincareSection,
    ShaftReference,
    Spectrum,
    VibrationChunk,
)
from rotorcm_msgs.srv import IdentifyBearing

from fault_analyzer_node._input import channel_list
from fault_analyzer_node.analysis import AnalyzerConfig
from fault_analyzer_node.baseline_loader import BaselineLoader, resolve_baseline_path
from fault_analyzer_node.excitation_buffer import ExcitationBuffer
from fault_analyzer_node.live import LiveAnalyzer, WindowResult
from fault_analyzer_node.node_params import SPECS, baseline_key, check_analyzer_params
from fault_analyzer_node.offline import baseline_from_bag
from fault_analyzer_node.outputs import window_messages
from fault_analyzer_node.trend_sink import severity_from_params, sink_from_params
from fault_analyzer_node.unbalance import RotorModel
from rotorcm.bearings import BearingGeometry, load_preset, load_preset_table
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.health import HealthPolicy, hardware_id
from rotorcm.messages import decode_block, decode_shaft
from rotorcm.ros.diagnostics import to_array
from rotorcm.ros.main import run_node
from rotorcm.ros.params import RuntimeParams, declare_all
from rotorcm.ros.qos import DIAGNOSTICS_QOS, RESULT_QOS, SENSOR_QOS
from rotorcm.signals import Quantity
from rotorcm.window_buffer import Event


class FaultAnalyzerNode(Node):
    """Analyzer node; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("fault_analyzer_node", **kwargs)
        self._p = declare_all(self, SPECS)
        self._params = RuntimeParams(self, SPECS,
                                     allow_protected=self._p["allow_runtime_reconfigure"])
        self._baseline_cache: tuple[tuple, object] | None = None
        self._baseline_lock = threading.Lock()
        self._startup_baseline = self._p["baseline_bag"]
        self._loader: BaselineLoader | None = None  # start-up: the baseline loads in place
        self._live = self._build(self._p)
        self._loader = BaselineLoader(on_loaded=self._baseline_loaded,
                                      on_failed=self._baseline_failed)
        self.add_on_set_parameters_callback(self._on_set)
        qos = RESULT_QOS
        self._pubs = {"spectrum": self.create_publisher(Spectrum, "analysis/spectrum", qos),
                      "envelope": self.create_publisher(Spectrum, "analysis/envelope_spectrum",
                                                        qos),
                      "poincare": self.create_publisher(PoincareSection, "analysis/poincare", qos),
                      "report": self.create_publisher(FaultReport, "analysis/fault_report", qos)}
        self._diag = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        self.create_subscription(VibrationChunk, self._p["vibration_topic"], self._on_chunk,
                                 SENSOR_QOS, raw=True)
        self.create_subscription(ShaftReference, self._p["shaft_topic"], self._on_shaft,
                                 SENSOR_QOS, raw=True)
        for topic in channel_list(self._p["fusion_topics"]):
            self.create_subscription(VibrationChunk, topic, self._on_companion, SENSOR_QOS,
                                     raw=True)
        self._exc = ExcitationBuffer(
            capacity_s=self._p["identification_buffer_s"],
            response_channels=channel_list(self._p["identification_channels"])[:2])
        self.create_subscription(VibrationChunk, "excitation/force", self._on_force, SENSOR_QOS,
                                 raw=True)
        self.create_service(IdentifyBearing, "~/identify_bearing", self._on_identify)
        self._trend = sink_from_params(self._p, self.hardware_id)  # issue 19: trend_db
        # /diagnostics runs on wall time in its own thread: under use_sim_time node timers stop
        # with /clock, but STALE must still be published (a steady-clock rclpy timer stalls
        # the executor in rclpy 7.1.6, so no timer is used for it)
        self._stop = threading.Event()
        self._status_thread = threading.Thread(target=self._status_loop, daemon=True,
                                               name="diagnostics")
        self._status_thread.start()
        self._due = threading.Event()
        self._worker = threading.Thread(target=self._analysis_loop, daemon=True, name="analysis")
        self._worker.start()

    @property
    def status_name(self) -> str:
        """``<fully qualified node name>: bearing <id>`` (unique per namespace)."""
        return (f"{self.get_fully_qualified_name()}: bearing "
                f"{self._p['bearing_id'] or self._p['bearing']}")

    @property
    def hardware_id(self) -> str:
        """``machine_id``, or the namespace while ``machine_id`` keeps its default."""
        default = next(s.default for s in SPECS if s.name == "machine_id")
        return hardware_id(self._p["machine_id"], self.get_namespace(), default=str(default))

    def _build(self, p: dict) -> LiveAnalyzer:
        check_analyzer_params(p)
        if p["n_balls"]:
            bearing = BearingGeometry.from_ball_and_pitch(
                n_balls=p["n_balls"], ball_diameter_m=p["ball_diameter_m"],
                pitch_diameter_m=p["pitch_diameter_m"], contact_angle_rad=p["contact_angle_rad"],
                name=p["bearing_id"] or "custom")
        else:
            bearing = load_preset(p["bearing"])
        rotor = (RotorModel.from_mapping(load_preset_table(p["rotor_model"]).get("rotor", {}))
                 if p["rotor_model"] else None)
        config = AnalyzerConfig(window_s=min(p["spectrum_segment_s"], p["window_s"]),
                                fluid_film=p["fluid_film"],
                                journal_channels=channel_list(p["journal_channels"]),
                                rotor=rotor, unbalance_alarm_m=p["unbalance_alarm_m"],
                                severity=severity_from_params(p))
        return LiveAnalyzer(
            bearing=bearing, window_s=p["window_s"], hop_s=p["hop_s"],
            config=config, shaft_speed_hz=p["shaft_speed_rpm"] / 60.0, channel=p["channel"],
            policy=HealthPolicy(p["warn_confidence"], p["confirm_confidence"]),
            stale_timeout_s=p["stale_timeout_s"], baseline=self._baseline(p, bearing, config),
            confirm_windows=p["confirm_windows"])

    def _baseline(self, p: dict, bearing: BearingGeometry, config: AnalyzerConfig):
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
        self.get_logger().info(f"loading the VC baseline {p['baseline_bag']!r} in the "
                               "background; analysing without one until it is loaded")
        return None

    def _load_baseline(self, path: str, p: dict, bearing: BearingGeometry,
                       config: AnalyzerConfig):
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
            self.get_logger().warning(f"baseline {path} is not healthy ({d.faults[0].type.value} "
                                      f"{d.faults[0].confidence:.2f}); used all the same")
        self.get_logger().info(f"VC baseline from {path}: {60 * base.shaft_hz:.0f} rpm, "
                               f"{sum(map(len, base.levels.values()))} lines on "
                               f"{len(base.levels)} channels")
        return base

    def _baseline_loaded(self, key: tuple, base) -> None:
        """Loader callback: cache the baseline; swap it in if the parameters still ask for it."""
        with self._baseline_lock:
            self._baseline_cache = (key, base)
            if baseline_key(self._p) == key:
                self._live.baseline = base
                self.get_logger().info("VC baseline swapped in")

    def _baseline_failed(self, key: tuple, exc: Exception) -> None:
        self.get_logger().error(f"VC baseline not loaded: {exc}; analysing without a baseline")

    def _swap(self, p: dict, live: LiveAnalyzer) -> None:
        """Install an accepted parameter set, with the baseline if it is already loaded."""
        with self._baseline_lock:
            cached = self._baseline_cache
            if p["baseline_bag"] and live.baseline is None and cached is not None \
                    and cached[0] == baseline_key(p):
                live.baseline = cached[1]
            # the window restarts only if the analysis changed (LiveAnalyzer.adopt)
            self._p, self._live = p, self._live.adopt(live)

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult

        try:
            changes = self._params.check(params)
            new = dict(self._p, **changes)
            live = self._build(new)
        except RotorcmError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._params.log_accepted(self._p, changes)
        self._swap(new, live)
        return SetParametersResult(successful=True)

    def _on_shaft(self, raw: bytes) -> None:
        try:
            self._live.push_shaft(decode_shaft(raw))
        except RotorcmError as exc:
            self.get_logger().warning(f"shaft reference skipped: {exc}",
                                      throttle_duration_sec=5.0)

    def _on_force(self, raw: bytes) -> None:
        try:
            self._exc.push_force(decode_block(raw))
        except RotorcmError as exc:
            self.get_logger().warning(f"force chunk skipped: {exc}", throttle_duration_sec=5.0)

    def _on_identify(self, request, response):
        """K, B and eigenvalues from the buffered stepped-sine force and response."""
        latest = self._live.latest
        try:
            raw, text = self._exc.identify(
                mass_kg=request.mass_kg or self._p["identification_mass_kg"],
                window_s=request.window_s, stamp_ns=self.get_clock().now().nanoseconds,
                frame_id=self._p["machine_id"],
                shaft_speed_hz=latest.diagnosis.shaft_hz if latest else 0.0)
        except RotorcmError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.coefficients = deserialize_message(raw, BearingCoefficients)
        response.success, response.message = True, text
        return response

    def _on_companion(self, raw: bytes) -> None:
        """A chunk of a fusion topic: buffered beside the main stream (a bad one is skipped
        with a throttled warning)."""
        try:
            self._live.push_companion(decode_block(raw))
        except RotorcmError as exc:
            self.get_logger().warning(f"fusion chunk skipped: {exc}", throttle_duration_sec=5.0)

    def _on_chunk(self, raw: bytes) -> None:
        try:
            block = decode_block(raw)
        except RotorcmError as exc:
            self.get_logger().warning(f"vibration chunk skipped: {exc}", throttle_duration_sec=5.0)
            return
        if block.quantity is Quantity.DISPLACEMENT:
            try:
                self._exc.push_response(block)
            except RotorcmError:
                pass  # the response channels are not in this stream: no identification
        try:
            res = self._live.push_block(block, time.monotonic())
        except RotorcmError as exc:
            self.get_logger().warning(f"vibration chunk skipped: {exc}", throttle_duration_sec=5.0)
            return
        if res.event is not Event.NONE:
            lost = f", {res.dropped_samples} samples" if res.dropped_samples else ""
            self.get_logger().warning(f"{res.event.value}{lost}; analysis window restarted",
                                      throttle_duration_sec=5.0)
        if self._live.ready():
            self._due.set()

    def _analysis_loop(self) -> None:
        """Analyse due windows off the receive path (a slow window skips, never drops input).

        Never dies: a failure of analysis or publishing is the status ERROR "analysis
        failed: …" (LiveAnalyzer.run_step), logged throttled, with the traceback of an
        unexpected error type once; the next due window is analysed as usual.
        """
        while not self._stop.is_set():
            try:
                if not self._due.wait(0.1):
                    continue
                self._due.clear()
                out = self._live.run_step(self._publish_results)
                if not self.context.ok():
                    return  # shut down under us (publishing failed for that reason)
                if out.trace:
                    self.get_logger().error(f"analysis failed (logged once):\n{out.trace}")
                if out.error:
                    self.get_logger().error(f"analysis failed: {out.error}",
                                            throttle_duration_sec=5.0)
                elif out.result is not None:
                    for note in out.result.diagnosis.notes:
                        self.get_logger().warning(note, throttle_duration_sec=30.0)
            except Exception:  # logging itself failed: the worker goes on
                if not self.context.ok():
                    return

    def _publish_results(self, r: WindowResult) -> None:
        if self._trend is not None and (problem := self._trend.record(r)):
            self.get_logger().warning(f"trend_db: {problem}", throttle_duration_sec=30.0)
        keep = r.outputs
        for name, _, raw in window_messages(r, self.hardware_id) if keep else ():
            if name in keep:
                self._pubs[name].publish(raw)

    def _status_loop(self) -> None:
        while not self._stop.wait(self._p["diagnostics_period_s"]):
            status = self._live.status(time.monotonic())
            if self._trend is not None:
                status = self._trend.apply(status)
            try:
                self._diag.publish(to_array(self.get_clock().now(), self.status_name,
                                            self.hardware_id, status))
            except Exception:  # context shut down under us: stop quietly
                return

    def destroy_node(self) -> None:
        """Stop the diagnostics thread, then destroy the node."""
        self._stop.set()
        self._loader.close()
        self._status_thread.join(timeout=5.0)
        self._worker.join(timeout=30.0)
        if self._trend is not None:
            self._trend.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of the ``fault_analyzer_node`` console script (accepts ``--ros-args``)."""
    return run_node(FaultAnalyzerNode, args)


if __name__ == "__main__":
    sys.exit(main())
