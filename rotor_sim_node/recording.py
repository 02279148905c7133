"""Write a simulation run to a rosbag2 MCAP bag (no rclpy).

The bag holds exactly the topics and messages ``rotor_sim_node`` publishes
(``/vibration/displacement``, ``/vibration/velocity``, ``/shaft/reference``, encoded by
:mod:`rotorcm.messages`, offered with sensor-data QoS) plus the full parameter set in the
bag's ``custom_data`` (``rotorcm.sim_params`` JSON, ``rotorcm.model``, ``rotorcm.preset``),
so a bag is self-describing and a simulated bag cannot be told from a recorded one.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rotor_sim_node.models import create_model, to_records
from rotorcm import __version__
from rotorcm.bag import BagWriter
from rotorcm.bag.keys import MODEL_KEY, PRESET_KEY, RUN_KEY, SIM_PARAMS_KEY, VERSION_KEY
from rotorcm.bag.synthetic import SENSOR_OFFER
from rotorcm.errors import ParameterError
from rotorcm.messages import SHAFT_TYPE, VIBRATION_TYPE, encode_block, encode_shaft
from rotorcm.signals import Quantity, parse_sensors
from rotorcm.validation import check_int, check_range

__all__ = ["ACCELERATION_TOPIC", "DEFAULT_SAMPLE_RATE_HZ", "TOPICS", "SimRecording",
           "record_simulation", "resolve_sample_rate"]

#: topic -> message type, as the simulation node publishes them (absolute names in bags)
TOPICS = {"/vibration/displacement": VIBRATION_TYPE, "/vibration/velocity": VIBRATION_TYPE,
          "/shaft/reference": SHAFT_TYPE}
#: optional accelerometer topic (localized defects are diagnosed from acceleration envelopes)
ACCELERATION_TOPIC = "/vibration/acceleration"
#: sensor sample rate when none is given (Hz); gas_journal: the nearest allowed rate
DEFAULT_SAMPLE_RATE_HZ = 20_000.0
#: relative tolerance of "the step rate divided by an integer" (a rate typed with 7
#: significant digits, e.g. 23873.25 for 47746.48.../2, is that rate)
RATE_RTOL = 1e-6


@dataclass(frozen=True, slots=True)
class SimRecording:
    """Summary of a written bag."""

    path: Path
    n_chunks: int
    n_samples: int
    sample_rate_hz: float
    duration_s: float
    wall_s: float
    n_topics: int = 3
    #: what was decided for the user (e.g. the sample rate moved to an allowed one)
    notes: tuple[str, ...] = ()


def _gas_step_rate_hz(overrides: dict[str, Any] | None) -> float:
    from rotor_sim_node.gas_journal import GasJournalParams

    return GasJournalParams().with_updates(**(overrides or {})).sample_rate_hz


def resolve_sample_rate(model: str, requested_hz: float | None, *,
                        overrides: dict[str, Any] | None = None) -> tuple[float, str | None]:
    """Sample rate (Hz) to simulate ``model`` at, and a note when it is not the one asked.

    Parameters
    ----------
    model : str
        ``ball_bearing`` or ``gas_journal``.
    requested_hz : float or None
        Requested sensor rate (Hz); None = :data:`DEFAULT_SAMPLE_RATE_HZ`; 0 = the model's
        native rate (only ``gas_journal`` has one: its step rate
        ``steps_per_revolution · ω/2π``).
    overrides : dict, optional
        Flat parameter overrides (the gas model's step rate depends on them).

    Returns
    -------
    rate_hz : float
        For ``gas_journal`` always the step rate divided by an integer d ≥ 1: the default
        becomes the nearest such rate; a given rate within a relative :data:`RATE_RTOL` of
        one is that rate.
    note : str or None
        Says which rate was used and why, when it differs from the request.

    Raises
    ------
    ParameterError
        0 for ``ball_bearing``; a given gas rate that is no step-rate divisor (the reason
        names the nearest allowed rates).
    """
    from rotor_sim_node.models import ModelKind

    kind = ModelKind(model)
    if kind is ModelKind.BALL_BEARING:
        if requested_hz is None:
            return DEFAULT_SAMPLE_RATE_HZ, None
        if requested_hz == 0:
            raise ParameterError("sample_rate_hz", requested_hz,
                                 "> 0 for the ball_bearing model (it has no native rate; 0 = "
                                 "native rate is the gas_journal model's step rate)")
        check_range("sample_rate_hz", requested_hz, 0.0, 1e7, lo_open=True)
        return float(requested_hz), None
    step = _gas_step_rate_hz(overrides)
    if requested_hz is not None:
        check_range("sample_rate_hz", requested_hz, 0.0, 1e7)
    if requested_hz == 0:
        return step, None
    target = DEFAULT_SAMPLE_RATE_HZ if requested_hz is None else float(requested_hz)
    ratio = step / target
    lo, hi = max(1, math.floor(ratio)), max(1, math.ceil(ratio))
    d = min((lo, hi), key=lambda k: abs(step / k - target))
    rate = step / d
    if requested_hz is None and rate != target:
        return rate, (f"sample rate {rate:.6g} Hz: the gas_journal model samples at its step "
                      f"rate {step:.8g} Hz divided by an integer; the default "
                      f"{DEFAULT_SAMPLE_RATE_HZ:g} Hz is not one, so the nearest (÷{d}) is "
                      "used")
    if abs(ratio - d) > RATE_RTOL * ratio:
        near = sorted({step / lo, step / hi}, reverse=True)
        raise ParameterError("sample_rate_hz", requested_hz,
                             f"the step rate {step:.8g} Hz divided by an integer ≥ 1 (nearest: "
                             f"{' or '.join(f'{r:.8g}' for r in near)} Hz; 0 = the step rate)")
    note = None if rate == target else (f"sample rate {rate:.10g} Hz (step rate {step:.10g} "
                                        f"Hz ÷ {d}), requested {target:.10g} Hz")
    return rate, note


def record_simulation(
    out: str | Path,
    *,
    model: str = "ball_bearing",
    preset: str = "jis6306",
    overrides: dict[str, Any] | None = None,
    duration_s: float,
    sample_rate_hz: float | None = None,
    discard_s: float = 0.0,
    chunk_samples: int = 1000,
    start_ns: int | None = None,
    frame_id: str = "machine",
    compression: str = "none",
    acceleration_noise_m_s2: float | None = None,
    seed: int = 0,
    sensors: Sequence[Quantity] = (Quantity.DISPLACEMENT, Quantity.VELOCITY),
    progress: Callable[[float], None] | None = None,
) -> SimRecording:
    """Simulate and write the bag.

    Parameters
    ----------
    out : path
        Bag directory to create (must not exist).
    model, preset, overrides
        Model kind, preset and flat parameter overrides (see ``rotorcm simulate --help``).
    duration_s : float
        Recorded duration (s), after ``discard_s`` of transient (s).
    sample_rate_hz : float, optional
        Sensor sample rate (Hz), resolved by :func:`resolve_sample_rate` (default 20 kHz,
        for ``gas_journal`` the nearest allowed rate; 0 = the gas model's step rate).
    chunk_samples : int
        Samples per message.
    start_ns : int, optional
        Stamp of the first recorded sample (ns since the epoch, ≥ 0); default: now.
    frame_id : str
        Frame id of the vibration chunks (machine id).
    compression : str
        Chunk compression: ``none``, ``zstd`` or ``lz4``.
    acceleration_noise_m_s2 : float, optional
        When given, also write ``/vibration/acceleration`` (from the model's right-hand
        side) with seeded white sensor noise of this standard deviation (m/s²), as an
        accelerometer would add.
    seed : int
        Seed of the accelerometer noise.
    sensors : sequence of Quantity
        Vibration quantities written (``/vibration/<quantity>``), as the node's ``sensors``
        parameter (:func:`rotorcm.signals.parse_sensors`); acceleration carries the model's
        ``noise_acceleration_m_per_s2`` (and ``acceleration_noise_m_s2`` on top when given).
    progress : callable, optional
        Called with the completed fraction (0..1) after each chunk.

    Raises
    ------
    ParameterError
        Invalid parameters or durations.
    """
    check_range("duration_s", duration_s, 0.0, 1e6, lo_open=True)
    check_range("discard_s", discard_s, 0.0, 1e6)
    check_int("chunk_samples", chunk_samples, 1, 10_000_000)
    if start_ns is not None:
        check_int("start_ns", start_ns, 0, 2**63 - 1)
    sensors = tuple(parse_sensors([q.name for q in sensors]))
    if acceleration_noise_m_s2 is not None:
        check_range("acceleration_noise_m_s2", acceleration_noise_m_s2, 0.0, 1e6)
        sensors = tuple(parse_sensors([q.name for q in {*sensors, Quantity.ACCELERATION}]))
    with_acc = Quantity.ACCELERATION in sensors
    extra_noise = acceleration_noise_m_s2 or 0.0
    rate_hz, note = resolve_sample_rate(model, sample_rate_hz, overrides=overrides)
    sim = create_model(model, preset=preset, sample_rate_hz=rate_hz, overrides=overrides,
                       with_acceleration=with_acc)
    rng = np.random.default_rng(seed)
    fs = sim.sample_rate_hz
    t0_ns = time.time_ns() if start_ns is None else int(start_ns)
    n_discard = round(discard_s * fs)
    while sim.sample_index < n_discard:
        sim.advance(min(1 << 16, n_discard - sim.sample_index))
    stream0_ns = t0_ns - round(n_discard * 1e9 / fs)
    n_total = max(1, round(duration_s * fs))
    custom = {MODEL_KEY: model, PRESET_KEY: preset,
              SIM_PARAMS_KEY: sim.params.to_json(), VERSION_KEY: __version__,
              RUN_KEY: json.dumps({"duration_s": duration_s, "discard_s": discard_s,
                                         "sample_rate_hz": fs, "chunk_samples": chunk_samples})}
    wall = time.perf_counter()
    n_chunks = done = 0
    with BagWriter(out, compression=compression, custom_data=custom) as writer:
        # topic and message order as before the sensor set existed: displacement, velocity,
        # shaft reference, acceleration
        order = [q for q in sensors if q is not Quantity.ACCELERATION]
        for q in order:
            writer.add_topic(f"/{q.topic}", VIBRATION_TYPE, offered_qos=[SENSOR_OFFER])
        writer.add_topic("/shaft/reference", SHAFT_TYPE, offered_qos=[SENSOR_OFFER])
        if with_acc:
            writer.add_topic(ACCELERATION_TOPIC, VIBRATION_TYPE, offered_qos=[SENSOR_OFFER])
        while done < n_total:
            chunk = sim.advance(min(chunk_samples, n_total - done))
            disp, vel, shaft = to_records(chunk, start_ns=stream0_ns, frame_id=frame_id)
            blocks = {Quantity.DISPLACEMENT: disp, Quantity.VELOCITY: vel}
            if with_acc:
                acc = chunk.acceleration
                if extra_noise > 0:
                    acc = acc + extra_noise * rng.standard_normal(acc.shape)
                blocks[Quantity.ACCELERATION] = dataclasses.replace(
                    disp, quantity=Quantity.ACCELERATION, unit=Quantity.ACCELERATION.si_unit,
                    samples=acc)
            for q in order:
                writer.write(f"/{q.topic}", blocks[q].stamp_ns, encode_block(blocks[q]))
            writer.write("/shaft/reference", shaft.stamp_ns, encode_shaft(shaft))
            if with_acc:
                acc_block = blocks[Quantity.ACCELERATION]
                writer.write(ACCELERATION_TOPIC, acc_block.stamp_ns, encode_block(acc_block))
            done += chunk.n_samples
            n_chunks += 1
            if progress is not None:
                progress(done / n_total)
    return SimRecording(Path(out), n_chunks, done, fs, done / fs, time.perf_counter() - wall,
                        n_topics=len(sensors) + 1, notes=(note,) if note else ())
