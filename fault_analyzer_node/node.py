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
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode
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
from fault_analyzer_node.live import LiveAnalyzer, WindowResult
from fault_analyzer_node.node_params import SPECS, check_analyzer_params
from fault_analyzer_node.outputs import window_messages
from fault_analyzer_node.runtime import AnalyzerRuntime
from fault_analyzer_node.trend_sink import sink_from_params
from rotorcm.errors import RotorcmError
from rotorcm.health import Status, hardware_id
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

    def _declare(self) -> None:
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
                                        keep_running=self.context.ok)
        self._pubs = {name: self._publisher(t, topic, RESULT_QOS)
                      for name, (t, topic) in _OUTPUTS.items()}
        self._diag = self._publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        self._identify_srv = self.create_service(IdentifyBearing, "~/identify_bearing",
                                                 self._on_identify)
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

    def _close_trend(self) -> None:
        if getattr(self, "_trend", None) is not None:
            self._trend.close()
            self._trend = None

    def _publish_results(self, r: WindowResult) -> None:
        trend = getattr(self, "_trend", None)
        if trend is not None and (problem := trend.record(r)):
            self.get_logger().warning(f"trend_db: {problem}", throttle_duration_sec=30.0)
        keep = r.outputs
        for name, _, raw in window_messages(r, self.hardware_id) if keep else ():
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

    def __init__(self, **kwargs) -> None:
        super().__init__("fault_analyzer_node", **kwargs)
        self._declare()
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

    def __init__(self, **kwargs) -> None:
        LifecycleNode.__init__(self, "fault_analyzer_node", **kwargs)
        self._declare()

    def _publisher(self, msg_type, topic: str, qos):
        return self.create_lifecycle_publisher(msg_type, topic, qos)


def main(args: list[str] | None = None) -> int:
    """Entry point of the ``fault_analyzer_node`` console script (accepts ``--ros-args``;
    ``--managed`` starts the lifecycle node, unconfigured)."""
    managed, rest = split_managed_flag(sys.argv if args is None else args)
    return run_node(ManagedFaultAnalyzerNode if managed else FaultAnalyzerNode, rest)


if __name__ == "__main__":
    sys.exit(main())
