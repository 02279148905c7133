"""``fault_analyzer_node``: diagnoses a vibration stream and reports on /diagnostics.

Thin ROS shell over :class:`fault_analyzer_node.runtime.AnalyzerRuntime` (state, baseline
cache, threads) and :class:`fault_analyzer_node.live.LiveAnalyzer` (analysis and status):
subscribes (sensor-data QoS, raw CDR) to a vibration topic and the shaft reference,
analyses sliding windows and publishes the amplitude and envelope spectra, the Poincaré
section, the fault report and a ``DiagnosticArray`` (as diagnostic_updater would: name
``<fully qualified node name>: bearing <id>``, hardware id = machine id, by default the
namespace) every ``diagnostics_period_s`` of wall time; the status semantics (STALE, sensor
fault, analysis failed, previous verdict) are those of
:class:`~fault_analyzer_node.live.LiveAnalyzer`. The analysis thread never dies: a failing
window becomes the status ERROR "analysis failed: …" and the next one is analysed.

Two forms share the wiring (:class:`_AnalyzerShell`): :class:`FaultAnalyzerNode` (plain:
analysing from construction) and :class:`ManagedFaultAnalyzerNode` (a lifecycle node,
``fault_analyzer_node --managed``): *configure* validates the parameters, loads the start-up
baseline and creates the publishers and ``~/identify_bearing``; *activate* subscribes and
starts the analysis and the diagnostics; *deactivate* unsubscribes and stops them (nothing
is published while inactive, ``/diagnostics`` included); *cleanup* frees the analyzer.

Fault sizes (issue 16, README "Live fault size"): built with a
:class:`~fault_analyzer_node.fit_worker.ForwardModel` (the ``fault_analyzer_node``
executable, :mod:`rotorcm.apps.analyzer_main`, gives the simulator), the node fits the
size of the top hypotheses every ``fit_every_windows`` windows off the receive path and on
demand through ``~/fit`` (``rotorcm_msgs/srv/FitFaults``, in its own callback group: a fit
of seconds occupies one thread of the multi-threaded executor, never the subscriptions);
the FaultReport hypotheses and ``/diagnostics`` carry the size. Built without one, every
fit is skipped with the reason "no forward model in this process".
"""

from __future__ import annotations

import sys
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.lifecycle import LifecycleNode
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rotorcm_msgs.msg import (
    BearingCoefficients,
    FaultHypothesis,
    FaultReport,
    PoincareSection,
    ShaftReference,
    Spectrum,
    VibrationChunk,
)
from rotorcm_msgs.srv import FitFaults, IdentifyBearing

from fault_analyzer_node._input import channel_list
from fault_analyzer_node.fit_worker import ForwardModel
from fault_analyzer_node.live import LiveAnalyzer, WindowResult
from fault_analyzer_node.node_params import SPECS, check_analyzer_params
from fault_analyzer_node.outputs import window_messages
from fault_analyzer_node.runtime import AnalyzerRuntime
from fault_analyzer_node.trend_sink import sink_from_params
from rotorcm.errors import RotorcmError
from rotorcm.health import Status, hardware_id
from rotorcm.messages import size_fields
from rotorcm.ros.diagnostics import to_array
from rotorcm.ros.main import run_node, split_managed_flag
from rotorcm.ros.managed import ManagedTransitions
from rotorcm.ros.params import RuntimeParams, declare_all
from rotorcm.ros.qos import DIAGNOSTICS_QOS, RESULT_QOS, SENSOR_QOS

_OUTPUTS = {"spectrum": (Spectrum, "analysis/spectrum"),
            "envelope": (Spectrum, "analysis/envelope_spectrum"),
            "poincare": (PoincareSection, "analysis/poincare"),
            "report": (FaultReport, "analysis/fault_report")}


class _AnalyzerShell(Node):
    """Wiring of the analyzer shared by the plain and the managed node: parameters,
    publishers, subscriptions and services around an :class:`AnalyzerRuntime`."""

    def _declare(self, forward_model: ForwardModel | None = None) -> None:
        self._forward_model = forward_model
        self._fit_srv: Any = None
        self._p = declare_all(self, SPECS)
        self._params = RuntimeParams(self, SPECS,
                                     allow_protected=self._p["allow_runtime_reconfigure"])
        self._startup_baseline = self._p["baseline_bag"]
        self._runtime: AnalyzerRuntime | None = None
        self._pubs: dict = {}
        self._diag = None
        self._subs: list = []
        self._identify_srv = None
        self.add_on_set_parameters_callback(self._on_set)

    # ------------------------------------------------------------------ what tests look at
    @property
    def _live(self) -> LiveAnalyzer:
        return self._runtime.live

    @property
    def _loader(self):
        return self._runtime.loader

    @property
    def _worker(self):
        return self._runtime.worker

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

    # ------------------------------------------------------------------ lifecycle steps
    def _configure(self) -> None:
        """Build the runtime from the current parameters (raises RotorcmError), then the
        publishers and the identification service."""
        self._p = {s.name: self.get_parameter(s.name).value for s in SPECS}
        self._runtime = AnalyzerRuntime(params=self._p, log=self.get_logger(),
                                        publish_results=self._publish_results,
                                        publish_status=self._publish_status,
                                        startup_baseline=self._startup_baseline,
                                        keep_running=self.context.ok,
                                        forward_model=self._forward_model)
        self._pubs = {name: self._publisher(t, topic, RESULT_QOS)
                      for name, (t, topic) in _OUTPUTS.items()}
        self._diag = self._publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        self._identify_srv = self.create_service(IdentifyBearing, "~/identify_bearing",
                                                 self._on_identify)
        # a fit takes seconds: its own group, so the subscriptions (default group) go on
        self._fit_srv = self.create_service(FitFaults, "~/fit", self._on_fit,
                                            callback_group=MutuallyExclusiveCallbackGroup())
        self._trend = sink_from_params(self._p, self.hardware_id)  # issue 19: trend_db

    def _activate(self) -> None:
        """Subscribe, then start the analysis and the diagnostics."""
        rt = self._runtime
        topics = [(self._p["vibration_topic"], rt.on_chunk),
                  (self._p["shaft_topic"], rt.on_shaft),
                  *[(t, rt.on_companion) for t in channel_list(self._p["fusion_topics"])],
                  ("excitation/force", rt.on_force)]
        types = {self._p["shaft_topic"]: ShaftReference}
        self._subs = [self.create_subscription(types.get(topic, VibrationChunk), topic, cb,
                                               SENSOR_QOS, raw=True) for topic, cb in topics]
        rt.start()

    def _deactivate(self) -> None:
        """Unsubscribe and stop the threads (returns once nothing more is published)."""
        for sub in self._subs:
            self.destroy_subscription(sub)
        self._subs = []
        if self._runtime is not None:
            self._runtime.stop()

    def _cleanup(self) -> None:
        """Free the runtime, the publishers and the service (back to unconfigured)."""
        self._deactivate()
        if self._runtime is not None:
            self._runtime.close()
            self._runtime = None
        self._close_trend()
        for pub in [*self._pubs.values(), self._diag]:
            if pub is not None:
                self._drop(pub)
        self._pubs, self._diag = {}, None
        if self._identify_srv is not None:
            self.destroy_service(self._identify_srv)
            self._identify_srv = None
        if self._fit_srv is not None:
            self.destroy_service(self._fit_srv)
            self._fit_srv = None

    def _publisher(self, msg_type, topic: str, qos):
        return self.create_publisher(msg_type, topic, qos)

    def _drop(self, pub) -> None:
        self.destroy_publisher(pub)

    # ------------------------------------------------------------------ callbacks
    def _on_set(self, params) -> SetParametersResult:
        try:
            changes = self._params.check(params)
            if self._runtime is None:  # unconfigured (managed): configure builds from it
                check_analyzer_params(dict(self._p, **changes))
            else:
                self._runtime.reconfigure(changes)
        except RotorcmError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._params.log_accepted(self._p, changes)
        self._p = dict(self._p, **changes)
        return SetParametersResult(successful=True)

    def _on_identify(self, request, response):
        """K, B and eigenvalues from the buffered stepped-sine force and response."""
        try:
            raw, text = self._runtime.identify(mass_kg=request.mass_kg,
                                               window_s=request.window_s,
                                               stamp_ns=self.get_clock().now().nanoseconds)
        except RotorcmError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.coefficients = deserialize_message(raw, BearingCoefficients)
        response.success, response.message = True, text
        return response

    def _on_fit(self, request, response):
        """Fit the newest window with a fault verdict; success false with the reason when
        there is no forward model, machine model, window or verdict, or nothing fitted."""
        if self._runtime is None:  # a managed node not configured
            response.success, response.message = False, "the analyzer is not configured"
            return response
        try:
            res = self._runtime.fit_now(max_hypotheses=int(request.max_hypotheses))
        except RotorcmError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.window_stamp.sec, response.window_stamp.nanosec = divmod(
            int(res.window_end_ns), 1_000_000_000)
        response.fit_s = float(res.fit_s)
        response.hypotheses = [
            FaultHypothesis(fault_type=f.type, confidence=float(f.confidence),
                            **size_fields(f.fault_fields()))
            for f in res.faults]
        response.success = True
        response.message = "; ".join(
            [f"{f.type}: {f.size['parameter']} {f.size['value']:.4g} {f.size['unit']}, misfit "
             f"{f.misfit:.2f}" if f.size else f"{f.type}: {f.note}" for f in res.faults]
            + ([res.note] if res.note else []))
        return response

    def _close_trend(self) -> None:
        if getattr(self, "_trend", None) is not None:
            self._trend.close()
            self._trend = None

    def _publish_results(self, r: WindowResult) -> None:
        trend = getattr(self, "_trend", None)
        if trend is not None and (problem := trend.record(r)):
            self.get_logger().warning(f"trend_db: {problem}", throttle_duration_sec=30.0)
        keep = r.outputs
        rt = self._runtime
        faults = rt.report_faults(r) if rt is not None and "report" in keep else None
        for name, _, raw in window_messages(r, self.hardware_id, faults) if keep else ():
            if name in keep:
                self._pubs[name].publish(raw)

    def _publish_status(self, status: Status) -> None:
        trend = getattr(self, "_trend", None)
        if trend is not None:
            status = trend.apply(status)
        self._diag.publish(to_array(self.get_clock().now(), self.status_name,
                                    self.hardware_id, status))

    def destroy_node(self) -> None:
        """Stop the threads and the baseline loader, then destroy the node."""
        if self._runtime is not None:
            self._runtime.close()
        self._close_trend()
        super().destroy_node()


class FaultAnalyzerNode(_AnalyzerShell):
    """Analyzer node (plain: analysing from construction); see the module docstring.

    Raises
    ------
    ParameterError
        Refused start-up parameters or an unusable start-up baseline.
    """

    def __init__(self, *, forward_model: ForwardModel | None = None, **kwargs) -> None:
        super().__init__("fault_analyzer_node", **kwargs)
        self._declare(forward_model)
        try:
            self._configure()
        except BaseException:
            super().destroy_node()
            raise
        self._activate()


class ManagedFaultAnalyzerNode(ManagedTransitions, _AnalyzerShell, LifecycleNode):
    """Analyzer node as a managed (lifecycle) node; see the module docstring.

    Starts unconfigured. A configure with refused parameters or an unusable baseline fails
    (the reason is logged) and leaves the node unconfigured.
    """

    def __init__(self, *, forward_model: ForwardModel | None = None, **kwargs) -> None:
        LifecycleNode.__init__(self, "fault_analyzer_node", **kwargs)
        self._declare(forward_model)

    def _publisher(self, msg_type, topic: str, qos):
        return self.create_lifecycle_publisher(msg_type, topic, qos)


def main(args: list[str] | None = None, *, forward_model: ForwardModel | None = None) -> int:
    """Run the node (accepts ``--ros-args``; ``--managed`` starts the lifecycle node,
    unconfigured). The ``fault_analyzer_node`` console script is
    :func:`rotorcm.apps.analyzer_main.main`, which passes the simulator as
    ``forward_model``; without one the node fits no fault size."""
    managed, rest = split_managed_flag(sys.argv if args is None else args)
    cls = ManagedFaultAnalyzerNode if managed else FaultAnalyzerNode
    return run_node(lambda: cls(forward_model=forward_model), rest)


if __name__ == "__main__":
    sys.exit(main())
