"""``rotor_sim_node``: streams a simulated rotor as a sensor would (thin ROS shell).

Publishes the ``VibrationChunk`` s of its ``sensors`` (displacement and velocity by default,
acceleration on request) and the ``ShaftReference``
(keyphasor) on relative topics, paced by ``real_time_factor`` (1 = wall clock, N = N×
faster, 0 = as fast as possible), optionally ``/clock``. Every physical and fault
parameter of the model is a ROS parameter; a change is applied between chunks and the
model continues from its current state; an invalid value is rejected with the core's
reason. ``~/reset`` restarts the model from equilibrium, keeping sample indexes contiguous.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from rotorcm_msgs.msg import ShaftReference, VibrationChunk
from std_srvs.srv import Trigger

from rotor_sim_node.excitation import AMPLITUDE_RANGE, FREQUENCY_RANGE, ExcitationTarget
from rotor_sim_node.models import model_param_specs
from rotor_sim_node.stream import ExcitationSetting, SimStream, check_excitation
from rotorcm.bearings import available_presets
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.messages import encode_block, encode_shaft
from rotorcm.paramspec import ParamSpec, renamed
from rotorcm.ros.main import run_node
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


class RotorSimNode(Node):
    """Simulation node; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("rotor_sim_node", **kwargs)
        cfg = declare_all(self, NODE_SPECS)
        specs = model_param_specs(cfg["model"], cfg["preset"])
        model_values = declare_all(self, specs)
        self._defaults = {s.name: s.default for s in specs}
        self._params = RuntimeParams(self, [*NODE_SPECS, *specs])
        self._cfg = cfg
        self._lock = threading.Lock()
        self._sensors = parse_sensors(cfg["sensors"])
        self._stream = SimStream(model=cfg["model"], preset=cfg["preset"],
                                 sample_rate_hz=cfg["sample_rate_hz"],
                                 start_ns=self.get_clock().now().nanoseconds,
                                 frame_id=cfg["machine_id"],
                                 overrides=self._changed(model_values),
                                 with_acceleration=Quantity.ACCELERATION in self._sensors)
        self._stream.set_excitation(self._excitation(cfg))
        self._model = self._stream.model
        self._wall0 = time.monotonic()
        self._sim0 = 0.0
        self._last_lag_log = 0.0
        self._warm = False
        self.add_on_set_parameters_callback(self._on_set)
        self._pub_vib = {q: self.create_publisher(VibrationChunk, q.topic, SENSOR_QOS)
                         for q in self._sensors}
        self._pub_s = self.create_publisher(ShaftReference, "shaft/reference", SENSOR_QOS)
        self._pub_c = self.create_publisher(Clock, "/clock", CLOCK_QOS)
        self._pub_f = self.create_publisher(VibrationChunk, "excitation/force", SENSOR_QOS)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._chunk_s = cfg["chunk_samples"] / self._model.sample_rate_hz
        self.create_timer(min(self._chunk_s, 0.02), self._tick)
        self.get_logger().info(f"{cfg['model']} ({cfg['preset']}), "
                               f"{self._model.sample_rate_hz:g} Hz x {cfg['chunk_samples']} "
                               "samples per chunk")

    def _changed(self, values: dict) -> dict:
        return {k: v for k, v in values.items() if v != self._defaults.get(k)}

    @staticmethod
    def _excitation(values: dict) -> ExcitationSetting:
        return ExcitationSetting(**{field: values[key] for key, field in _EXC.items()})

    def _on_set(self, params) -> SetParametersResult:
        """Validate every parameter of the set (ROS names in the reason), then apply it.

        The excitation is checked against the model before anything changes, so a
        rejected set leaves the stream as it was."""
        try:
            changes = self._params.check(params)
            old = {k: self.get_parameter(k).value for k in changes}
            flat = {k: v for k, v in changes.items() if k not in _NODE_KEYS}
            exc = {k: v for k, v in changes.items() if k in _EXC}
            with self._lock:
                setting = self._excitation({**self._cfg, **exc}) if exc else None
                if setting is not None:
                    check_excitation(setting, self._stream.model)
                if flat:
                    self._stream.update(**flat)
                if setting is not None:
                    self._stream.set_excitation(setting)
                    self._cfg.update(exc)
        except ParameterError as err:
            return SetParametersResult(successful=False,
                                       reason=str(renamed(err, _EXC_ROS_NAMES)))
        except RotorcmError as err:
            return SetParametersResult(successful=False, reason=str(err))
        if "real_time_factor" in changes:
            self._repace(changes["real_time_factor"])
        if "publish_clock" in changes:
            self._cfg["publish_clock"] = changes["publish_clock"]
        self._params.log_accepted(old, changes)
        return SetParametersResult(successful=True)

    def _repace(self, rtf: float) -> None:
        with self._lock:
            self._cfg["real_time_factor"] = rtf
            self._wall0, self._sim0 = time.monotonic(), self._sim_time()

    def _sim_time(self) -> float:
        return self._stream.time_s

    def _on_reset(self, request, response):
        with self._lock:
            self._stream.reset()
        response.success, response.message = True, "model reset to static equilibrium"
        return response

    def _tick(self) -> None:
        rtf = self._cfg["real_time_factor"]
        budget = time.monotonic() + 0.05
        while time.monotonic() < budget:
            with self._lock:
                if rtf > 0:
                    target = self._sim0 + (time.monotonic() - self._wall0) * rtf
                    if self._sim_time() + self._chunk_s > target + 1e-9:
                        return
                out = self._stream.advance(self._cfg["chunk_samples"])
                sim_ns = self._stream.start_ns + int(round(self._sim_time() * 1e9))
            for q, block in ((Quantity.DISPLACEMENT, out.displacement),
                             (Quantity.VELOCITY, out.velocity),
                             (Quantity.ACCELERATION, out.acceleration)):
                if q in self._pub_vib and block is not None:
                    self._pub_vib[q].publish(encode_block(block))
            self._pub_s.publish(encode_shaft(out.shaft))
            if out.force is not None:
                self._pub_f.publish(encode_block(out.force))
            if self._cfg["publish_clock"]:
                self._pub_c.publish(Clock(clock=rclpy.time.Time(nanoseconds=sim_ns).to_msg()))
            if not self._warm:  # the first chunk includes numba compilation: pace from here
                self._warm = True
                self._repace(rtf)
        self._log_lag(rtf)

    def _log_lag(self, rtf: float) -> None:
        if rtf <= 0:
            return
        wall = time.monotonic() - self._wall0
        if wall < 2.0:
            return
        achieved = (self._sim_time() - self._sim0) / wall if wall > 0 else rtf
        if achieved < 0.9 * rtf and time.monotonic() - self._last_lag_log > 5.0:
            self._last_lag_log = time.monotonic()
            self.get_logger().warning(f"cannot keep real_time_factor {rtf:g}: achieved "
                                      f"{achieved:.2f} (samples stay contiguous)")


def main(args: list[str] | None = None) -> int:
    """Entry point of the ``rotor_sim_node`` console script (accepts ``--ros-args``)."""
    return run_node(RotorSimNode, args)


if __name__ == "__main__":
    sys.exit(main())
