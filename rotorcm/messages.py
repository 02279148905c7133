"""Conversion between core records and ``rotorcm_msgs`` messages (CDR), without rclpy.

Nodes publish the bytes from these encoders with ``publisher.publish(raw)`` and decode
what they receive with ``raw=True`` subscriptions, so a live stream and a bag written by
``rotorcm simulate`` carry identical payloads.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.typestore import deserialize, serialize, typestore

__all__ = [
    "BEARING_COEFFICIENTS_TYPE",
    "FAULT_REPORT_TYPE",
    "POINCARE_TYPE",
    "SAMPLE_RATE_RANGE_HZ",
    "SHAFT_TYPE",
    "SPECTRUM_TYPE",
    "VIBRATION_TYPE",
    "check_sample_rate",
    "decode_block",
    "decode_shaft",
    "encode_block",
    "encode_shaft",
    "header",
    "make_bearing_coefficients",
    "make_fault_report",
    "make_poincare",
    "make_spectrum",
    "ns_to_time",
    "size_fields",
    "time_to_ns",
]

VIBRATION_TYPE = "rotorcm_msgs/msg/VibrationChunk"
SHAFT_TYPE = "rotorcm_msgs/msg/ShaftReference"
SPECTRUM_TYPE = "rotorcm_msgs/msg/Spectrum"
POINCARE_TYPE = "rotorcm_msgs/msg/PoincareSection"
FAULT_REPORT_TYPE = "rotorcm_msgs/msg/FaultReport"
BEARING_COEFFICIENTS_TYPE = "rotorcm_msgs/msg/BearingCoefficients"
#: sample rates a received chunk may declare (Hz): beyond them the stamp arithmetic of a
#: window (n · 1e9 / rate ns) overflows or is meaningless
SAMPLE_RATE_RANGE_HZ = (1e-3, 1e9)


def _cls(msgtype: str) -> Any:
    return typestore().types[msgtype]


def ns_to_time(t_ns: int) -> Any:
    """``builtin_interfaces/Time`` for ``t_ns`` nanoseconds (non-negative).

    Raises
    ------
    SignalError
        ``t_ns`` is negative.
    """
    t_ns = int(t_ns)
    if t_ns < 0:
        msg = f"time stamps must be >= 0 ns, got {t_ns}"
        raise SignalError(msg)
    return _cls("builtin_interfaces/msg/Time")(sec=t_ns // 1_000_000_000,
                                               nanosec=t_ns % 1_000_000_000)


def time_to_ns(t: Any) -> int:
    """Nanoseconds of a ``builtin_interfaces/Time`` (rosbags or rclpy object)."""
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def header(stamp_ns: int, frame_id: str) -> Any:
    """``std_msgs/Header``."""
    return _cls("std_msgs/msg/Header")(stamp=ns_to_time(stamp_ns), frame_id=str(frame_id))


def encode_block(block: VibrationBlock) -> bytes:
    """CDR bytes of the ``VibrationChunk`` for ``block`` (samples channel-major)."""
    msg = _cls(VIBRATION_TYPE)(
        header=header(block.stamp_ns, block.frame_id),
        quantity=int(block.quantity),
        unit=block.unit,
        sample_rate_hz=float(block.sample_rate_hz),
        first_sample_index=int(block.first_sample_index),
        samples_per_channel=block.n_samples,
        channel_names=list(block.channel_names),
        samples=np.ascontiguousarray(block.samples, dtype=np.float64).reshape(-1),
    )
    return serialize(msg, VIBRATION_TYPE)


def check_sample_rate(rate_hz: float) -> float:
    """``rate_hz`` (Hz) if within :data:`SAMPLE_RATE_RANGE_HZ`.

    Raises
    ------
    SignalError
        Outside the range (or NaN); the message names the range.
    """
    lo, hi = SAMPLE_RATE_RANGE_HZ
    if not lo <= rate_hz <= hi:  # False for NaN too
        err = f"sample_rate_hz={rate_hz!r} outside the supported [{lo:g}, {hi:g}] Hz"
        raise SignalError(err)
    return float(rate_hz)


def decode_block(raw: bytes | memoryview) -> VibrationBlock:
    """VibrationBlock from ``VibrationChunk`` CDR bytes.

    Raises
    ------
    SignalError
        No channel, no sample, repeated channel names, sample count inconsistent with
        channel count × samples_per_channel, unknown quantity, a sample rate outside
        :data:`SAMPLE_RATE_RANGE_HZ`, or a malformed payload.
    """
    try:
        msg = deserialize(raw, VIBRATION_TYPE)
    except Exception as exc:  # rosbags raises several types for malformed CDR
        err = f"malformed VibrationChunk payload ({len(raw)} bytes): {exc}"
        raise SignalError(err) from None
    n_ch, n = len(msg.channel_names), int(msg.samples_per_channel)
    if n_ch == 0 or n == 0:
        err = (f"VibrationChunk holds no data: {n_ch} channels x {n} samples per channel "
               "(channel_names and samples_per_channel must both be non-empty)")
        raise SignalError(err)
    if len(set(msg.channel_names)) != n_ch:
        err = f"VibrationChunk repeats channel names: {list(msg.channel_names)}"
        raise SignalError(err)
    if msg.samples.size != n_ch * n:
        err = (f"VibrationChunk holds {msg.samples.size} samples, expected "
               f"{n_ch} channels x {n} = {n_ch * n}")
        raise SignalError(err)
    try:
        quantity = Quantity(msg.quantity)
    except ValueError:
        err = f"VibrationChunk has unknown quantity {msg.quantity}"
        raise SignalError(err) from None
    return VibrationBlock(
        stamp_ns=time_to_ns(msg.header.stamp),
        frame_id=msg.header.frame_id,
        quantity=quantity,
        unit=msg.unit,
        sample_rate_hz=check_sample_rate(float(msg.sample_rate_hz)),
        first_sample_index=int(msg.first_sample_index),
        channel_names=tuple(msg.channel_names),
        samples=np.asarray(msg.samples, dtype=np.float64).reshape(n_ch, n),
    )


def encode_shaft(ref: ShaftReference) -> bytes:
    """CDR bytes of the ``ShaftReference`` message for ``ref``."""
    msg = _cls(SHAFT_TYPE)(
        header=header(ref.stamp_ns, ref.frame_id),
        keyphasor_times=[ns_to_time(t) for t in ref.keyphasor_ns],
        first_revolution_index=int(ref.first_revolution_index),
        shaft_speed_hz=float(ref.shaft_speed_hz),
        shaft_angle_rad=float(ref.shaft_angle_rad),
        interval_s=float(ref.interval_s),
    )
    return serialize(msg, SHAFT_TYPE)


def decode_shaft(raw: bytes | memoryview) -> ShaftReference:
    """ShaftReference from ``ShaftReference`` CDR bytes (raises SignalError if malformed).

    Raises
    ------
    SignalError
        The payload is not a CDR ``ShaftReference``.
    """
    try:
        msg = deserialize(raw, SHAFT_TYPE)
    except Exception as exc:
        err = f"malformed ShaftReference payload ({len(raw)} bytes): {exc}"
        raise SignalError(err) from None
    return ShaftReference(
        stamp_ns=time_to_ns(msg.header.stamp),
        frame_id=msg.header.frame_id,
        keyphasor_ns=np.array([time_to_ns(t) for t in msg.keyphasor_times], dtype=np.int64),
        first_revolution_index=int(msg.first_revolution_index),
        shaft_speed_hz=float(msg.shaft_speed_hz),
        shaft_angle_rad=float(msg.shaft_angle_rad),
        interval_s=float(msg.interval_s),
    )


def make_spectrum(
    *,
    stamp_ns: int,
    frame_id: str,
    kind: int,
    f0: float,
    df: float,
    amplitudes: np.ndarray,
    channel_names: Sequence[str],
    window: str = "hann",
    averages: int = 1,
    axis_unit: str = "Hz",
    amplitude_unit: str = "",
    band_hz: tuple[float, float] = (0.0, 0.0),
) -> Any:
    """``Spectrum`` message; ``amplitudes`` has shape (n_channels, n_bins).

    Raises
    ------
    SignalError
        ``amplitudes`` has not one row per channel name.
    """
    amps = np.atleast_2d(np.asarray(amplitudes, dtype=np.float64))
    if amps.shape[0] != len(channel_names):
        msg = f"amplitudes has {amps.shape[0]} rows for {len(channel_names)} channels"
        raise SignalError(msg)
    return _cls(SPECTRUM_TYPE)(
        header=header(stamp_ns, frame_id), kind=int(kind), window=window,
        averages=int(averages), f0=float(f0), df=float(df), axis_unit=axis_unit,
        amplitude_unit=amplitude_unit, band_low_hz=float(band_hz[0]),
        band_high_hz=float(band_hz[1]), channel_names=list(channel_names),
        bins_per_channel=int(amps.shape[1]), amplitudes=amps.reshape(-1).copy(),
    )


def make_poincare(
    *,
    stamp_ns: int,
    frame_id: str,
    section: int,
    period_s: float,
    points: np.ndarray,
    coordinate_names: Sequence[str],
    unit: str = "m",
    motion_type: str = "",
) -> Any:
    """``PoincareSection`` message; ``points`` has shape (n_points, n_coordinates)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, len(coordinate_names))
    return _cls(POINCARE_TYPE)(
        header=header(stamp_ns, frame_id), section=int(section), period_s=float(period_s),
        coordinate_names=list(coordinate_names), unit=unit, point_count=int(pts.shape[0]),
        points=pts.reshape(-1).copy(), motion_type=motion_type,
    )


def size_fields(fault: dict[str, Any]) -> dict[str, Any]:
    """``FaultHypothesis`` size fields from a fault dict's ``size`` (``{parameter, value, low,
    high, unit}`` as ``rotorcm analyze --fit`` gives it), ``misfit`` and ``size_note``; a fault
    that was not fitted gets ``""`` and NaN."""
    nan = float("nan")
    size = fault.get("size") or {}

    def num(v: Any) -> float:
        return nan if v is None else float(v)

    return {"size_parameter": str(size.get("parameter", "")),
            "size_unit": str(size.get("unit", "")), "size_value": num(size.get("value")),
            "size_low": num(size.get("low")), "size_high": num(size.get("high")),
            "misfit": num(fault.get("misfit")), "size_note": str(fault.get("size_note", ""))}


def make_fault_report(
    *,
    stamp_ns: int,
    frame_id: str,
    machine_id: str,
    bearing: str,
    window_s: float,
    shaft_hz: float,
    vc_hz: float,
    motion_type: str,
    faults: Sequence[dict[str, Any]],
    peaks: Sequence[dict[str, Any]],
    overall: dict[str, dict[str, Any]] | None = None,
    iso20816: dict[str, Any] | None = None,
) -> Any:
    """``FaultReport`` from the analyzer's JSON-contract dicts.

    ``faults`` items: ``{type, confidence, severity, evidence}``; ``peaks`` items:
    ``{freq_hz, amplitude, label}`` plus optional ``spectrum`` and ``channel``; ``overall``
    and ``iso20816`` as in ``rotorcm analyze --json`` (levels NaN and zone "" without them).
    """
    nan = float("nan")
    iso = iso20816 or {}
    lv = overall or {}

    def col(key: str, scale: float) -> np.ndarray:
        return np.array([nan if v.get(key) is None else float(v[key]) * scale
                         for v in lv.values()], dtype=np.float64)

    band = iso.get("band_hz", (nan, nan))
    hyp = _cls("rotorcm_msgs/msg/FaultHypothesis")
    peak = _cls("rotorcm_msgs/msg/SpectralPeak")
    return _cls(FAULT_REPORT_TYPE)(
        header=header(stamp_ns, frame_id), machine_id=machine_id, bearing=bearing,
        window_s=float(window_s), shaft_hz=float(shaft_hz), vc_hz=float(vc_hz),
        motion_type=motion_type,
        hypotheses=[hyp(fault_type=str(f["type"]), confidence=float(f["confidence"]),
                        severity=float(f.get("severity", 0.0)), evidence=str(f.get("evidence", "")),
                        **size_fields(f))
                    for f in faults],
        peaks=[peak(frequency_hz=float(p["freq_hz"]), amplitude=float(p["amplitude"]),
                    label=str(p.get("label", "")), spectrum=str(p.get("spectrum", "amplitude")),
                    channel=str(p.get("channel", "")))
               for p in peaks],
        velocity_band_low_hz=float(band[0]), velocity_band_high_hz=float(band[1]),
        velocity_rms_m_s=(float(iso["velocity_rms_mm_s"]) * 1e-3 if iso else nan),
        iso20816_zone=str(iso.get("zone", "")),
        iso20816_machine_group=str(iso.get("machine_group", "")),
        iso20816_foundation=str(iso.get("foundation", "")),
        iso20816_channel=str(iso.get("channel", "")),
        level_channels=list(lv),
        channel_velocity_rms_m_s=col("velocity_rms_mm_s", 1e-3),
        channel_displacement_pp_m=col("displacement_pp_um", 1e-6),
        channel_acceleration_rms_m_s2=col("acceleration_rms_m_s2", 1.0),
        channel_acceleration_peak_m_s2=col("acceleration_peak_m_s2", 1.0),
        channel_crest_factor=col("crest_factor", 1.0),
        channel_kurtosis=col("kurtosis", 1.0),
        shaft_displacement_zone=str((iso.get("shaft_displacement") or {}).get("zone", "")),
    )


def make_bearing_coefficients(
    *,
    stamp_ns: int,
    frame_id: str,
    shaft_speed_hz: float,
    mass_kg: float,
    stiffness: np.ndarray,
    damping: np.ndarray,
    excitation_frequencies_hz: Sequence[float] | np.ndarray,
    eigenfrequencies_hz: Sequence[float] | np.ndarray,
    eigendampings_hz: Sequence[float] | np.ndarray,
    damping_ratios: Sequence[float] | np.ndarray,
    stable: bool,
    condition_number: float,
    relative_residual: float,
) -> Any:
    """``BearingCoefficients``; ``stiffness`` (N/m) and ``damping`` (N s/m) are 2×2."""
    f64 = np.float64
    return _cls(BEARING_COEFFICIENTS_TYPE)(
        header=header(stamp_ns, frame_id), shaft_speed_hz=float(shaft_speed_hz),
        mass_kg=float(mass_kg),
        stiffness_n_per_m=np.asarray(stiffness, dtype=f64).reshape(4).copy(),
        damping_n_s_per_m=np.asarray(damping, dtype=f64).reshape(4).copy(),
        excitation_frequencies_hz=np.asarray(excitation_frequencies_hz, dtype=f64),
        eigenfrequencies_hz=np.asarray(eigenfrequencies_hz, dtype=f64),
        eigendampings_hz=np.asarray(eigendampings_hz, dtype=f64),
        damping_ratios=np.asarray(damping_ratios, dtype=f64),
        stable=bool(stable), condition_number=float(condition_number),
        relative_residual=float(relative_residual),
    )
