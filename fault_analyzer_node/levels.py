"""Overall vibration levels per channel and the ISO 20816 evaluation zone (no ROS).

Per channel of a record (mean removed first):

- velocity r.m.s. in the band ``band_hz`` (default 10-1000 Hz, ISO 20816-1/-3 [1]_):
  the velocity spectrum is formed in the frequency domain from the record's quantity,
  ``V = jω X`` (displacement, differentiated), ``V = X`` (velocity) or ``V = X / (jω)``
  (acceleration, integrated), the bins outside the band are dropped and the r.m.s. follows
  from Parseval's theorem over the whole record (rectangular window: exact for a whole
  number of periods, leakage otherwise); the band is cut at the Nyquist frequency;
- displacement peak-to-peak (max - min) of displacement records, the shaft-probe quantity
  of ISO 20816 / API 670 practice [2]_ (None for other quantities);
- acceleration r.m.s. and peak (|a| max) over the whole band 0-Nyquist, of the measured
  acceleration, else of the velocity or displacement record differentiated in the
  frequency domain;
- crest factor (peak / r.m.s.) and kurtosis (``E[a^4] / E[a^2]^2``, 3 for a Gaussian
  signal) of that acceleration signal: impacts of localized bearing defects raise both.

With several simultaneous records of one machine (e.g. displacement and velocity of the
same channels) each level comes from the most direct record (velocity r.m.s.: velocity,
else acceleration, else displacement; acceleration levels: acceleration, else velocity,
else displacement; ``sources`` says which). The zone (:mod:`rotorcm.iso20816`) is judged on
the channel with the largest velocity r.m.s.; with the shaft speed known, the largest
displacement p-p also gets its relative-shaft-vibration zone (ISO 7919-3 boundaries
``k / sqrt(n)``, :func:`rotorcm.iso20816.shaft_limits`).

References
----------
.. [1] ISO 20816-1:2016 and ISO 20816-3:2022, broad-band velocity r.m.s., 10-1000 Hz.
.. [2] API 670, Machinery Protection Systems, 5th ed.: radial shaft vibration as
   displacement peak-to-peak.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sp_fft

from rotorcm.errors import ParameterError, SignalError
from rotorcm.iso20816 import (
    Foundation,
    MachineGroup,
    Zone,
    ZoneLimits,
    shaft_limits,
    zone_limits,
)
from rotorcm.signals import Quantity, VibrationBlock
from rotorcm.validation import check_range

__all__ = [
    "UNIT_SCALE",
    "ChannelLevels",
    "OverallLevels",
    "SeverityConfig",
    "acceleration_signal",
    "overall_levels",
    "velocity_rms",
]

#: factor to SI (m, m/s, m/s^2) of the units a record may carry, per quantity
UNIT_SCALE: dict[Quantity, dict[str, float]] = {
    Quantity.DISPLACEMENT: {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "mil": 25.4e-6},
    Quantity.VELOCITY: {"m/s": 1.0, "mm/s": 1e-3, "in/s": 25.4e-3},
    Quantity.ACCELERATION: {"m/s^2": 1.0, "m/s2": 1.0, "m/s²": 1.0, "mm/s^2": 1e-3,
                            "g": 9.80665},
}
#: order of preference of the source record of each level
_VELOCITY_FROM = (Quantity.VELOCITY, Quantity.ACCELERATION, Quantity.DISPLACEMENT)
_ACCEL_FROM = (Quantity.ACCELERATION, Quantity.VELOCITY, Quantity.DISPLACEMENT)


@dataclass(frozen=True, slots=True)
class SeverityConfig:
    """Machine class and band of the overall levels.

    Attributes
    ----------
    machine_group : MachineGroup
        ISO 20816-3 group (``group1`` > 300 kW, ``group2`` 15-300 kW).
    foundation : Foundation
        ``rigid`` or ``flexible`` support.
    band_low_hz, band_high_hz : float
        Band of the velocity r.m.s. (Hz), default 10-1000 Hz (ISO 20816-3 for machines
        above 600 r/min; 2-1000 Hz below).
    """

    machine_group: MachineGroup = MachineGroup.GROUP2
    foundation: Foundation = Foundation.RIGID
    band_low_hz: float = 10.0
    band_high_hz: float = 1000.0

    def __post_init__(self) -> None:
        if not isinstance(self.machine_group, MachineGroup):
            raise ParameterError("machine_group", self.machine_group,
                                 ", ".join(g.value for g in MachineGroup))
        if not isinstance(self.foundation, Foundation):
            raise ParameterError("foundation", self.foundation,
                                 ", ".join(f.value for f in Foundation))
        check_range("band_low_hz", self.band_low_hz, 0.0, 1e5)
        check_range("band_high_hz", self.band_high_hz, self.band_low_hz, 1e6, lo_open=True)

    @property
    def limits(self) -> ZoneLimits:
        """Zone boundaries of this machine group and foundation."""
        return zone_limits(self.machine_group, self.foundation)

    @property
    def band_label(self) -> str:
        """``10-1000 Hz``."""
        return f"{self.band_low_hz:g}-{self.band_high_hz:g} Hz"


@dataclass(frozen=True, slots=True)
class ChannelLevels:
    """Overall levels of one channel (SI units).

    Attributes
    ----------
    velocity_rms_m_s : float
        Velocity r.m.s. in the band (m/s).
    displacement_pp_m : float or None
        Displacement peak-to-peak (m), displacement records only.
    acceleration_rms_m_s2, acceleration_peak_m_s2 : float
        Acceleration r.m.s. and peak (m/s^2).
    crest_factor, kurtosis : float
        Of the acceleration signal (-); NaN for a zero signal.
    sources : dict
        ``{level: quantity}`` of the record each level was derived from.
    """

    velocity_rms_m_s: float
    displacement_pp_m: float | None
    acceleration_rms_m_s2: float
    acceleration_peak_m_s2: float
    crest_factor: float
    kurtosis: float
    sources: dict[str, str] = field(default_factory=dict)

    def as_dict(self) -> dict[str, float | None]:
        """``rotorcm analyze --json`` ``overall[CHANNEL]`` (non-finite values as None)."""
        def num(v: float | None, scale: float = 1.0) -> float | None:
            return None if v is None or not math.isfinite(v) else round(v * scale, 6)
        return {"velocity_rms_mm_s": num(self.velocity_rms_m_s, 1e3),
                "displacement_pp_um": num(self.displacement_pp_m, 1e6),
                "acceleration_rms_m_s2": num(self.acceleration_rms_m_s2),
                "acceleration_peak_m_s2": num(self.acceleration_peak_m_s2),
                "crest_factor": num(self.crest_factor),
                "kurtosis": num(self.kurtosis)}


@dataclass(frozen=True, slots=True)
class OverallLevels:
    """Levels of every channel and the zone of the worst one."""

    channels: dict[str, ChannelLevels]
    config: SeverityConfig
    shaft_hz: float | None = None

    @property
    def worst_channel(self) -> str:
        """Channel with the largest velocity r.m.s."""
        return max(self.channels, key=lambda c: self.channels[c].velocity_rms_m_s)

    @property
    def velocity_rms_m_s(self) -> float:
        """Velocity r.m.s. of the worst channel (m/s)."""
        return self.channels[self.worst_channel].velocity_rms_m_s

    @property
    def zone(self) -> Zone:
        """ISO 20816 zone of the worst channel."""
        return self.config.limits.zone(self.velocity_rms_m_s)

    def iso_dict(self) -> dict[str, object]:
        """``rotorcm analyze --json`` ``iso20816``: zone, machine_group, foundation,
        velocity_rms_mm_s, channel, band_hz, limits_mm_s, source."""
        lim = self.config.limits
        return {"zone": self.zone.value, "machine_group": self.config.machine_group.value,
                "foundation": self.config.foundation.value,
                "velocity_rms_mm_s": round(self.velocity_rms_m_s * 1e3, 6),
                "channel": self.worst_channel,
                "band_hz": [self.config.band_low_hz, self.config.band_high_hz],
                "limits_mm_s": {"ab": round(lim.ab_m_s * 1e3, 6),
                                "bc": round(lim.bc_m_s * 1e3, 6),
                                "cd": round(lim.cd_m_s * 1e3, 6)},
                "source": lim.source,
                **({"shaft_displacement": shaft} if (shaft := self.shaft_dict()) else {})}

    def shaft_dict(self) -> dict[str, object] | None:
        """Relative shaft vibration: the largest displacement p-p, its channel and zone
        (:func:`rotorcm.iso20816.shaft_limits` at ``shaft_hz``); None without displacement
        records or speed."""
        pp = {c: lv.displacement_pp_m for c, lv in self.channels.items()
              if lv.displacement_pp_m is not None and math.isfinite(lv.displacement_pp_m)}
        if not pp or not self.shaft_hz or not math.isfinite(self.shaft_hz):
            return None
        ch = max(pp, key=lambda c: pp[c])
        lim = shaft_limits(self.shaft_hz)
        return {"zone": lim.zone(pp[ch]).value, "displacement_pp_um": round(pp[ch] * 1e6, 6),
                "channel": ch, "speed_rpm": round(lim.speed_rpm, 3),
                "limits_um": {"ab": round(lim.ab_m * 1e6, 3), "bc": round(lim.bc_m * 1e6, 3),
                              "cd": round(lim.cd_m * 1e6, 3)},
                "source": lim.source}

    def overall_dict(self) -> dict[str, dict[str, float | None]]:
        """``rotorcm analyze --json`` ``overall``: ``{CHANNEL: {...}}``."""
        return {c: lv.as_dict() for c, lv in self.channels.items()}


def _si(block: VibrationBlock) -> np.ndarray:
    """Samples of ``block`` in SI units, mean removed per channel.

    Raises
    ------
    SignalError
        A quantity without overall levels (force) or a unit not in :data:`UNIT_SCALE`.
    """
    units = UNIT_SCALE.get(block.quantity)
    if units is None:
        msg = f"no overall vibration levels of a {block.quantity.name.lower()} record"
        raise SignalError(msg)
    scale = units.get(block.unit)
    if scale is None:
        msg = (f"unit {block.unit!r} of a {block.quantity.name.lower()} record is not one of "
               f"{', '.join(units)}: no overall levels")
        raise SignalError(msg)
    x = block.samples * scale
    return x - x.mean(axis=1, keepdims=True)


def _velocity_rms_of_spectrum(spec: np.ndarray, f: np.ndarray, n: int, quantity: Quantity,
                              band_hz: tuple[float, float]) -> np.ndarray:
    """Band-limited velocity r.m.s. per row from the one-sided ``rfft`` rows of ``n``
    samples (Parseval: each bin but DC and an even ``n``'s Nyquist bin counts twice)."""
    keep = (f >= band_hz[0]) & (f <= band_hz[1]) & (f > 0)
    sub, fk = spec[:, keep], f[keep]
    w = 2.0 * np.pi * fk
    weight = np.full(fk.size, 2.0)
    if n % 2 == 0 and fk.size and fk[-1] == f[-1]:
        weight[-1] = 1.0
    with np.errstate(over="ignore", invalid="ignore"):  # huge samples: inf (the caller says)
        power = sub.real ** 2 + sub.imag ** 2
        if quantity is Quantity.DISPLACEMENT:
            power = power * w ** 2
        elif quantity is Quantity.ACCELERATION:
            power = power / w ** 2
        return np.sqrt(power @ weight) / n


def velocity_rms(samples: np.ndarray, sample_rate_hz: float, quantity: Quantity, *,
                 band_hz: tuple[float, float] = (10.0, 1000.0)) -> np.ndarray:
    """Velocity r.m.s. per row in a band (m/s for SI input), from any quantity.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        Displacement (m), velocity (m/s) or acceleration (m/s^2), mean removed.
    sample_rate_hz : float
        Sample rate (Hz).
    quantity : Quantity
        What ``samples`` measure.
    band_hz : (float, float)
        Band (Hz), cut at the Nyquist frequency.

    Returns
    -------
    ndarray, shape (n_channels,)
    """
    x = np.atleast_2d(np.asarray(samples, dtype=np.float64))
    n = x.shape[1]
    f = sp_fft.rfftfreq(n, 1.0 / sample_rate_hz)
    return _velocity_rms_of_spectrum(sp_fft.rfft(x, axis=1), f, n, quantity, band_hz)


def _acceleration(x: np.ndarray, spec: np.ndarray, f: np.ndarray, quantity: Quantity) -> np.ndarray:
    if quantity is Quantity.ACCELERATION:
        return x
    jw = 2j * np.pi * f
    order = 1 if quantity is Quantity.VELOCITY else 2
    return sp_fft.irfft(spec * jw ** order, n=x.shape[1], axis=1)


def acceleration_signal(samples: np.ndarray, sample_rate_hz: float,
                        quantity: Quantity) -> np.ndarray:
    """Acceleration rows (m/s^2 for SI input): the samples themselves, or velocity /
    displacement differentiated once / twice in the frequency domain."""
    x = np.atleast_2d(np.asarray(samples, dtype=np.float64))
    if quantity is Quantity.ACCELERATION:
        return x
    return _acceleration(x, sp_fft.rfft(x, axis=1),
                         sp_fft.rfftfreq(x.shape[1], 1.0 / sample_rate_hz), quantity)


def _block_levels(block: VibrationBlock, cfg: SeverityConfig) -> dict[str, dict[str, float]]:
    x = _si(block)
    n = x.shape[1]
    spec = sp_fft.rfft(x, axis=1)
    f = sp_fft.rfftfreq(n, 1.0 / block.sample_rate_hz)
    vel = _velocity_rms_of_spectrum(spec, f, n, block.quantity,
                                    (cfg.band_low_hz, cfg.band_high_hz))
    if not np.isfinite(vel).all():
        msg = (f"record {block.frame_id!r}: velocity RMS overflows (samples too large): "
               "no overall levels")
        raise SignalError(msg)
    with np.errstate(over="ignore", invalid="ignore"):  # huge samples: inf, shown as None
        acc = _acceleration(x, spec, f, block.quantity)
        a2 = acc * acc
        ms = a2.mean(axis=1)
        rms = np.sqrt(ms)
        peak = np.abs(acc).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        crest = np.where(rms > 0, peak / rms, np.nan)
        kurt = np.where(ms > 0, (a2 * a2).mean(axis=1) / ms ** 2, np.nan)
    pp = np.ptp(x, axis=1) if block.quantity is Quantity.DISPLACEMENT else None
    return {ch: {"vel": float(vel[i]), "pp": float(pp[i]) if pp is not None else math.nan,
                 "arms": float(rms[i]), "apeak": float(peak[i]), "crest": float(crest[i]),
                 "kurt": float(kurt[i])}
            for i, ch in enumerate(block.channel_names)}


def overall_levels(blocks: VibrationBlock | Sequence[VibrationBlock],
                   config: SeverityConfig | None = None, *,
                   shaft_hz: float | None = None) -> OverallLevels:
    """Overall levels of every channel of one or several simultaneous records.

    Parameters
    ----------
    blocks : VibrationBlock or sequence of VibrationBlock
        Displacement, velocity or acceleration records (force records are skipped).
    config : SeverityConfig, optional
        Machine group, foundation and band (default group 2, rigid, 10-1000 Hz).
    shaft_hz : float, optional
        Shaft speed (Hz): the relative-shaft-vibration zone of displacement records.

    Returns
    -------
    OverallLevels

    Raises
    ------
    SignalError
        No vibration record, a record with non-finite samples or an unknown unit.
    """
    cfg = config or SeverityConfig()
    recs = [blocks] if isinstance(blocks, VibrationBlock) else list(blocks)
    per_q: dict[Quantity, dict[str, dict[str, float]]] = {}
    for b in recs:
        if b.quantity is Quantity.FORCE:
            continue
        if b.n_samples < 2 or not np.isfinite(b.samples).all():
            msg = f"record {b.frame_id!r} is empty or not finite: no overall levels"
            raise SignalError(msg)
        per_q.setdefault(b.quantity, {}).update(_block_levels(b, cfg))
    if not per_q:
        msg = "no displacement, velocity or acceleration record: no overall levels"
        raise SignalError(msg)
    names = list(dict.fromkeys(c for q in per_q.values() for c in q))
    out = {}
    for ch in names:
        vq = next(q for q in _VELOCITY_FROM if ch in per_q.get(q, {}))
        aq = next(q for q in _ACCEL_FROM if ch in per_q.get(q, {}))
        dq = per_q.get(Quantity.DISPLACEMENT, {}).get(ch)
        a = per_q[aq][ch]
        out[ch] = ChannelLevels(
            velocity_rms_m_s=per_q[vq][ch]["vel"],
            displacement_pp_m=None if dq is None else dq["pp"],
            acceleration_rms_m_s2=a["arms"], acceleration_peak_m_s2=a["apeak"],
            crest_factor=a["crest"], kurtosis=a["kurt"],
            sources={"velocity": vq.name.lower(), "acceleration": aq.name.lower(),
                     **({"displacement": "displacement"} if dq is not None else {})})
    return OverallLevels(channels=out, config=cfg, shaft_hz=shaft_hz)
