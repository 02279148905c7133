"""``rotor_sim_node``: streams a simulated rotor as a sensor would (thin ROS shell).

Publishes the ``VibrationChunk`` s of its ``sensors`` (displacement and velocity by default,
acceleration on request) and the ``ShaftReference``
(keyphasor) on relative topics, paced by ``real_time_factor`` (1 = wall clock, N = N×
faster, 0 = as fast as possible; :class:`rotor_sim_node.pacing.Pacer`). ``/clock`` is
advertised only while ``publish_clock`` is true, ``excitation/force`` only while an
excitation is on (``excitation_amplitude_n`` > 0). Every physical and fault
parameter of the model is a ROS parameter; a change is applied between chunks and the
model continues from its current state; an invalid value is rejected with the core's
reason. ``~/reset`` restarts the model from equilibrium, keeping sample indexes contiguous.

Two forms share the wiring (:class:`_SimShell`): :class:`RotorSimNode` (plain: configured
and publishing from construction) and :class:`ManagedRotorSimNode` (a lifecycle node,
``rotor_sim_node --managed``): *configure* validates the parameters and builds the model,
the publishers and ``~/reset``; *activate* starts the paced timer; *deactivate* stops it
(the stream keeps its state and continues with contiguous indexes); *cleanup* frees the
model and the publishers. Nothing is published outside the active state.
"""

from __future__ import annotations

import dataclasses
import sys
import threading

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from rotorcm_msgs.msg import ShaftReference, VibrationChunk
from std_srvs.srv import Trigger

from rotor_sim_node.excitation import AMPLITUDE_RANGE, FREQUENCY_RANGE, ExcitationTarget
from rotor_sim_node.models import model_param_specs
from rotor_sim_node.pacing import Pacer
from rotor_sim_node.stream import ExcitationSetting, SimStream, check_excitation
from rotorcm.bearings import available_presets
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.messages import encode_block, encode_shaft
from rotorcm.paramspec import ParamSpec, renamed
from rotorcm.ros.main import run_node, split_managed_flag
from rotorcm.ros.managed import ManagedTransitions
from rotorcm.ros.params import RuntimeParams, declare_all
from rotorcm.ros.qos import CLOCK_QOS, SENSOR_QOS
from rotorcm.signals import Quantity, parse_sensors

NODE_SPECS = [
    ParamSpec("model", "ball_bearing", "simulator model", read_only=True,
              choices=("ball_bearing", "gas_journal")),
    ParamSpec("preset", "jis6306", "bearing/rotor preset (rotorcm/presets)", read_only=True,
              choices=tuple(available_presets())),
    ParamSpec("sample_rate_hz", 20000.0, "sensor sample rate (0 = the model's native rate; "
              "gas_journal: its step rate or an integer divisor)", "Hz", 0.0, 1e6, read_only=True),
    ParamSpec("chunk_samples", 1000, "samples per published chunk", "", 10, 1_000_000,
              read_only=True),
    ParamSpec("real_time_factor", 1.0, "pace: 1 = wall clock, N = N x faster, 0 = as fast as "
              "possible", "", 0.0, 1000.0),
    ParamSpec("publish_clock", False, "publish /clock with the simulated time"),
    ParamSpec("sensors", "displacement,velocity", "published vibration quantities, "
              "comma-separated: displacement, velocity, acceleration (on vibration/<quantity>; "
              "acceleration: ball_bearing model, noise noise_acceleration_m_per_s2)",
              read_only=True),
    ParamSpec("machine_id", "machine", "machine id (frame and diagnostics hardware id)",
              read_only=True),
    ParamSpec.ranged("excitation_amplitude_n", 0.0, "harmonic excitation force amplitude "
                     "(0 = off), published on excitation/force", "N", AMPLITUDE_RANGE),
    ParamSpec.ranged("excitation_frequency_hz", 50.0, "excitation frequency", "Hz",
                     FREQUENCY_RANGE),
    ParamSpec("excitation_direction", "x", "excitation direction", choices=("x", "y")),
    ParamSpec("excitation_target", "journals", "excited mass (journals, journal_left, "
              "journal_right, disc; gas model: sleeve, rotor)",
              choices=tuple(t.value for t in ExcitationTarget)),
]
_EXC = {f"excitation_{f.name}": f.name for f in dataclasses.fields(ExcitationSetting)}
#: core (HarmonicForce / ExcitationSetting) field name -> ROS parameter name
_EXC_ROS_NAMES = {field: key for key, field in _EXC.items()}
_NODE_KEYS = {s.name for s in NODE_SPECS}


class _SimShell(Node):
    """Wiring of the simulator shared by the plain and the managed node.

    :meth:`_declare` (construction) declares the parameters; :meth:`_configure` builds the
    stream from their values (raises RotorcmError) with the publishers and ``~/reset``;
    :meth:`_activate` / :meth:`_deactivate` start and stop the paced timer;
    :meth:`_cleanup` frees what configure built. Locks: ``_lock`` guards the stream and the
    node settings, ``_run_lock`` one chunk from integration to its last publish (so no chunk
    is published once deactivate returned), ``_pub_lock`` the optional publishers.
    """

    def _declare(self) -> None:
        cfg = declare_all(self, NODE_SPECS)
        self._model_specs = model_param_specs(cfg["model"], cfg["preset"])
        declare_all(self, self._model_specs)
        self._defaults = {s.name: s.default for s in self._model_specs}
        self._params = RuntimeParams(self, [*NODE_SPECS, *self._model_specs])
        self._cfg = cfg
        self._lock = threading.Lock()
        self._run_lock = threading.Lock()
        self._pub_lock = threading.Lock()
        self._stream: SimStream | None = None
        self._pacer: Pacer | None = None
        self._timer = None
        self._active = False
        self._pub_vib: dict = {}
        self._pub_s = self._pub_c = self._pub_f = None
        self._reset_srv = None
        self.add_on_set_parameters_callback(self._on_set)

    # ------------------------------------------------------------------ lifecycle steps
    def _configure(self) -> None:
        """Build the stream from the current parameter values, then the publishers."""
        cfg = {s.name: self.get_parameter(s.name).value for s in NODE_SPECS}
        model_values = {s.name: self.get_parameter(s.name).value for s in self._model_specs}
        sensors = parse_sensors(cfg["sensors"])
        stream = SimStream(model=cfg["model"], preset=cfg["preset"],
                           sample_rate_hz=cfg["sample_rate_hz"],
                           start_ns=self.get_clock().now().nanoseconds,
                           frame_id=cfg["machine_id"],
                           overrides=self._changed(model_values),
                           with_acceleration=Quantity.ACCELERATION in sensors)
        stream.set_excitation(self._excitation(cfg))
        with self._lock:
            self._cfg, self._sensors, self._stream = cfg, sensors, stream
            self._model = stream.model
            self._chunk_s = cfg["chunk_samples"] / stream.model.sample_rate_hz
            self._pacer = Pacer(cfg["real_time_factor"], sim_time_s=stream.time_s)
        self._pub_vib = {q: self._publisher(VibrationChunk, q.topic, SENSOR_QOS)
                         for q in sensors}
        self._pub_s = self._publisher(ShaftReference, "shaft/reference", SENSOR_QOS)
        self._reset_srv = self.create_service(Trigger, "~/reset", self._on_reset)
        self._sync_publishers()
        self.get_logger().info(f"{cfg['model']} ({cfg['preset']}), "
                               f"{stream.model.sample_rate_hz:g} Hz x {cfg['chunk_samples']} "
                               "samples per chunk")

    def _activate(self) -> None:
        """Pace from now and start the timer. Before the first chunk the stream's clock is
        anchored at now (configure may lie long before); later re-activations keep the
        stamps on the sample clock (they then lag the wall time spent inactive)."""
        with self._lock:
            if self._stream is not None and self._stream.sample_index == 0:
                self._stream.start_ns = self.get_clock().now().nanoseconds
        self._repace(self._cfg["real_time_factor"])
        with self._run_lock:
            self._active = True
        self._timer = self.create_timer(min(self._chunk_s, 0.02), self._tick)

    def _deactivate(self) -> None:
        """Stop the timer; returns after the chunk in flight (if any) was published."""
        with self._run_lock:
            self._active = False
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None

    def _cleanup(self) -> None:
        """Free the stream, the publishers and ``~/reset`` (back to unconfigured)."""
        self._deactivate()
        with self._pub_lock:
            pubs = [*self._pub_vib.values(), self._pub_s, self._pub_c, self._pub_f]
            self._pub_vib, self._pub_s, self._pub_c, self._pub_f = {}, None, None, None
        for pub in pubs:
            if pub is not None:
                self._drop(pub)
        if self._reset_srv is not None:
            self.destroy_service(self._reset_srv)
            self._reset_srv = None
        with self._lock:
            self._stream = self._pacer = None

    # ------------------------------------------------------------------ publishers
    def _publisher(self, msg_type, topic: str, qos):
        """A publisher (the managed node: a lifecycle publisher, enabled while active)."""
        return self.create_publisher(msg_type, topic, qos)

    def _drop(self, pub) -> None:
        self.destroy_publisher(pub)

    def _sync_publishers(self) -> None:
        """Advertise ``/clock`` only with ``publish_clock`` and ``excitation/force`` only
        while an excitation is on; withdraw them otherwise."""
        with self._lock:
            stream = self._stream
            if stream is None:
                return
            want_clock = bool(self._cfg["publish_clock"])
            want_force = stream.excitation.amplitude_n > 0
        gone = []
        with self._pub_lock:
            if want_clock and self._pub_c is None:
                self._pub_c = self._publisher(Clock, "/clock", CLOCK_QOS)
            elif not want_clock and self._pub_c is not None:
                gone.append(self._pub_c)
                self._pub_c = None
            if want_force and self._pub_f is None:
                self._pub_f = self._publisher(VibrationChunk, "excitation/force", SENSOR_QOS)
            elif not want_force and self._pub_f is not None:
                gone.append(self._pub_f)
                self._pub_f = None
            for pub in gone:
                self._drop(pub)

    # ------------------------------------------------------------------ parameters
    def _changed(self, values: dict) -> dict:
        return {k: v for k, v in values.items() if v != self._defaults.get(k)}

    @staticmethod
    def _excitation(values: dict) -> ExcitationSetting:
        return ExcitationSetting(**{field: values[key] for key, field in _EXC.items()})

    def _on_set(self, params) -> SetParametersResult:
        """Validate every parameter of the set (ROS names in the reason), then apply it.

        The excitation is checked against the model before anything changes, so a
        rejected set leaves the stream as it was. Unconfigured (managed node), the set is
        checked against the specs only; configure builds the model from it."""
        try:
            changes = self._params.check(params)
            old = {k: self.get_parameter(k).value for k in changes}
            flat = {k: v for k, v in changes.items() if k not in _NODE_KEYS}
            exc = {k: v for k, v in changes.items() if k in _EXC}
            with self._lock:
                setting = self._excitation({**self._cfg, **exc}) if exc else None
                if self._stream is not None:
                    if setting is not None:
                        check_excitation(setting, self._stream.model)
                    if flat:
                        self._stream.update(**flat)
                    if setting is not None:
                        self._stream.set_excitation(setting)
                self._cfg.update({k: v for k, v in changes.items() if k in _NODE_KEYS})
        except ParameterError as err:
            return SetParametersResult(successful=False,
                                       reason=str(renamed(err, _EXC_ROS_NAMES)))
        except RotorcmError as err:
            return SetParametersResult(successful=False, reason=str(err))
        if "real_time_factor" in changes:
            self._repace(changes["real_time_factor"])
        self._sync_publishers()
        self._params.log_accepted(old, changes)
        return SetParametersResult(successful=True)

    def _repace(self, rtf: float) -> None:
        with self._lock:
            self._cfg["real_time_factor"] = rtf
            if self._pacer is not None and self._stream is not None:
                self._pacer.repace(rtf, self._stream.time_s)

    def _on_reset(self, request, response):
        with self._lock:
            if self._stream is not None:
                self._stream.reset()
        response.success, response.message = True, "model reset to static equilibrium"
        return response

    # ------------------------------------------------------------------ streaming
    def _tick(self) -> None:
        """Timer: the due chunks of one burst (:meth:`Pacer.burst`), then any lag warning."""
        with self._lock:
            stream, pacer, chunk_s = self._stream, self._pacer, self._chunk_s
        if stream is None or pacer is None:
            return
        warning = pacer.burst(lambda: stream.time_s, chunk_s, self._produce)
        if warning:
            self.get_logger().warning(warning)

    def _produce(self) -> bool:
        """Integrate and publish one chunk; False once the node is no longer active."""
        with self._run_lock:
            if not self._active:
                return False
            with self._lock:
                if self._stream is None:
                    return False
                out = self._stream.advance(self._cfg["chunk_samples"])
                sim_ns = self._stream.start_ns + int(round(self._stream.time_s * 1e9))
            for q, block in ((Quantity.DISPLACEMENT, out.displacement),
                             (Quantity.VELOCITY, out.velocity),
                             (Quantity.ACCELERATION, out.acceleration)):
                if q in self._pub_vib and block is not None:
                    self._pub_vib[q].publish(encode_block(block))
            self._pub_s.publish(encode_shaft(out.shaft))
            with self._pub_lock:
                if out.force is not None and self._pub_f is not None:
                    self._pub_f.publish(encode_block(out.force))
                if self._pub_c is not None:
                    self._pub_c.publish(Clock(clock=rclpy.time.Time(nanoseconds=sim_ns).to_msg()))
        return True


class RotorSimNode(_SimShell):
    """Simulation node (plain: configured and publishing from construction); see the module
    docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("rotor_sim_node", **kwargs)
        self._declare()
        self._configure()
        self._activate()


class ManagedRotorSimNode(ManagedTransitions, _SimShell, LifecycleNode):
    """Simulation node as a managed (lifecycle) node; see the module docstring.

    Starts unconfigured. A configure whose parameters the model refuses fails (the reason
    is logged) and leaves the node unconfigured, so it can be fixed and configured again.
    """

    def __init__(self, **kwargs) -> None:
        LifecycleNode.__init__(self, "rotor_sim_node", **kwargs)
        self._declare()

    def _publisher(self, msg_type, topic: str, qos):
        pub = self.create_lifecycle_publisher(msg_type, topic, qos)
        if self._active:  # advertised at run time (publish_clock, excitation) while active
            pub.on_activate(None)
        return pub


def main(args: list[str] | None = None) -> int:
    """Entry point of the ``rotor_sim_node`` console script (accepts ``--ros-args``;
    ``--managed`` starts the lifecycle node, unconfigured)."""
    managed, rest = split_managed_flag(sys.argv if args is None else args)
    return run_node(ManagedRotorSimNode if managed else RotorSimNode, rest)


if __name__ == "__main__":
    sys.exit(main())
