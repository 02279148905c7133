"""What every file-format reader returns and how it becomes SI core records.

A reader (:mod:`~rotorcm.importers.uff`, ``tdms``, ``wav``, ``table``, ``matfile``) returns
a :class:`RawRecord`: the samples as stored, one row per channel, the sample rate and what
the file says about unit, quantity and speed. :func:`finish` applies the user's
:class:`ImportOptions` (channel selection, ``--scale``, ``--unit``, ``--quantity``,
``--rpm``), converts to SI and builds the :class:`~rotorcm.signals.VibrationBlock` and
:class:`~rotorcm.signals.ShaftReference` (none when the speed is unknown).

Nothing is guessed silently: a unit the file does not state must be given, non-finite
samples, channels of unequal length and an empty record are refused (SignalError), and the
metadata states where the rate, unit and speed came from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotorcm.errors import ParameterError, SignalError
from rotorcm.importers.units import unit_conversion
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.validation import check_range

__all__ = ["ImportOptions", "ImportedRecord", "RawRecord", "finish", "stack_channels"]


@dataclass(frozen=True, slots=True)
class ImportOptions:
    """What the user states about a record (``rotorcm import`` options), validated.

    Parameters
    ----------
    quantity : Quantity, optional
        Measured quantity; default from the unit (or the file).
    unit : str, optional
        Unit of the stored samples (after ``scale``); default the file's.
    rpm : float, optional
        Shaft speed (rev/min), > 0; default the file's, else none (no shaft reference).
    sample_rate_hz : float, optional
        Sample rate (Hz), > 0; overrides the file's (and is required where it has none).
    channels : tuple of str
        Channels to import, in this order (empty: all).
    variable : str, optional
        MAT variable, dotted for struct fields (``bearing.gs``).
    group : str, optional
        TDMS group.
    scale : float
        Factor applied to the stored numbers first (e.g. a WAV file's full-scale value in
        ``unit``, or a sensitivity), finite and non-zero.
    stamp_ns : int
        Time of the first sample when the file has none (ns).
    """

    quantity: Quantity | None = None
    unit: str | None = None
    rpm: float | None = None
    sample_rate_hz: float | None = None
    channels: tuple[str, ...] = ()
    variable: str | None = None
    group: str | None = None
    scale: float = 1.0
    stamp_ns: int = 0

    def __post_init__(self) -> None:
        if self.quantity is not None and not isinstance(self.quantity, Quantity):
            raise ParameterError("quantity", self.quantity,
                                 ", ".join(q.name.lower() for q in Quantity))
        if self.unit is not None:
            unit_conversion(self.unit, self.quantity)
        if self.rpm is not None:
            check_range("rpm", self.rpm, 0.0, 1e7, lo_open=True)
        if self.sample_rate_hz is not None:
            check_range("sample_rate_hz", self.sample_rate_hz, 0.0, 1e9, lo_open=True)
        s = check_range("scale", self.scale)
        if s == 0.0:
            raise ParameterError("scale", self.scale, "a finite number other than 0")
        if len(set(self.channels)) != len(self.channels) or any(not c for c in self.channels):
            raise ParameterError("channels", ",".join(self.channels),
                                 "distinct non-empty channel names")


@dataclass(frozen=True, slots=True)
class RawRecord:
    """Samples as a reader found them.

    Attributes
    ----------
    samples : ndarray, shape (n_channels, n)
        Stored values (float64).
    channel_names : tuple of str
    sample_rate_hz : float or None
        From the file (None: the user must give it).
    unit : str or None
        Unit label of the file (None: not stated).
    quantity : Quantity or None
        Quantity the file states (UFF data type), if any.
    rpm : float or None
        Shaft speed the file states (rev/min).
    stamp_ns : int or None
        Time of the first sample the file states (ns since the epoch).
    metadata : dict
        What was read (format, file, variable or group, sources).
    """

    samples: np.ndarray = field(repr=False)
    channel_names: tuple[str, ...]
    sample_rate_hz: float | None
    unit: str | None
    metadata: dict[str, object]
    quantity: Quantity | None = None
    rpm: float | None = None
    stamp_ns: int | None = None


@dataclass(frozen=True, slots=True)
class ImportedRecord:
    """One imported record in SI: the block, its shaft reference (None: speed unknown) and
    the metadata stored with the bag."""

    block: VibrationBlock = field(repr=False)
    shaft: ShaftReference | None = field(repr=False)
    metadata: dict[str, object]

    @property
    def rpm(self) -> float | None:
        """Shaft speed (rev/min), None when unknown."""
        return None if self.shaft is None else 60.0 * self.shaft.shaft_speed_hz


def stack_channels(columns: list[np.ndarray], names: list[str], where: str) -> np.ndarray:
    """Channels of one record as an (n_channels, n) float64 array.

    Raises
    ------
    SignalError
        No channel, or channels of different lengths (named with their lengths).
    """
    if not columns:
        msg = f"{where} holds no channel"
        raise SignalError(msg)
    lengths = {n: int(c.size) for n, c in zip(names, columns, strict=True)}
    if len(set(lengths.values())) > 1:
        shown = ", ".join(f"{n} {k}" for n, k in lengths.items())
        msg = f"{where}: channels differ in length ({shown} samples); one record is expected"
        raise SignalError(msg)
    return np.vstack([np.asarray(c, dtype=np.float64).reshape(-1) for c in columns])


def _select(raw: RawRecord, channels: tuple[str, ...], where: str) -> tuple[np.ndarray,
                                                                            tuple[str, ...]]:
    if not channels:
        return raw.samples, raw.channel_names
    missing = [c for c in channels if c not in raw.channel_names]
    if missing:
        msg = (f"{where} has no channel {', '.join(missing)}; it holds "
               f"{', '.join(raw.channel_names)}")
        raise SignalError(msg)
    rows = [raw.channel_names.index(c) for c in channels]
    return raw.samples[rows], channels


def finish(raw: RawRecord, options: ImportOptions, *, where: str) -> ImportedRecord:
    """Apply ``options`` to ``raw``, convert to SI, build the core records.

    Raises
    ------
    SignalError
        Unknown channel, empty record, NaN/inf samples, no sample rate, no unit.
    ParameterError
        Unknown unit, or a unit that measures another quantity than the one given.
    """
    samples, names = _select(raw, options.channels, where)
    if samples.shape[1] == 0:
        msg = f"{where} holds no samples"
        raise SignalError(msg)
    bad = ~np.isfinite(samples)
    if bad.any():
        ch, k = (int(i) for i in np.argwhere(bad)[0])
        msg = (f"{where}: channel {names[ch]} holds NaN/inf samples ({int(bad.sum())} of "
               f"{samples.size}, the first at sample {k}); they are not imported as numbers")
        raise SignalError(msg)
    meta = dict(raw.metadata)
    if options.sample_rate_hz is not None:
        fs, meta["sample_rate_source"] = options.sample_rate_hz, "given (--sample-rate)"
    elif raw.sample_rate_hz is not None:
        fs = raw.sample_rate_hz
        meta.setdefault("sample_rate_source", "file")
    else:
        msg = f"{where} does not state the sample rate: pass --sample-rate HZ"
        raise SignalError(msg)
    check_range("sample_rate_hz", fs, 0.0, 1e9, lo_open=True)
    unit = options.unit or raw.unit
    if unit is None:
        msg = (f"{where} does not state the unit of its samples: pass --unit (e.g. g, m/s^2, "
               "mm/s, um; --quantity is then implied)")
        raise SignalError(msg)
    quantity = (options.quantity if options.quantity is not None  # DISPLACEMENT is 0
                else raw.quantity if options.unit is None else None)
    conv = unit_conversion(unit, quantity)
    factor = options.scale * conv.factor
    rpm = options.rpm if options.rpm is not None else raw.rpm
    rpm_source = ("given (--rpm)" if options.rpm is not None
                  else "file" if raw.rpm is not None else None)
    stamp = raw.stamp_ns if raw.stamp_ns is not None else int(options.stamp_ns)
    si = samples * factor
    block = VibrationBlock(stamp_ns=stamp, frame_id=str(meta.get("format", "import")),
                           quantity=conv.quantity, unit=conv.quantity.si_unit,
                           sample_rate_hz=float(fs), first_sample_index=0,
                           channel_names=tuple(names), samples=si)
    shaft = None
    if rpm is not None:
        if not (math.isfinite(rpm) and rpm > 0):
            msg = f"{where}: the stored shaft speed {rpm!r} rev/min is unusable; pass --rpm"
            raise SignalError(msg)
        shaft = ShaftReference(stamp_ns=stamp, frame_id="shaft",
                               keyphasor_ns=np.zeros(0, dtype=np.int64),
                               first_revolution_index=0, shaft_speed_hz=rpm / 60.0,
                               shaft_angle_rad=0.0, interval_s=si.shape[1] / fs)
    meta.update({
        "channels": list(names), "sample_rate_hz": float(fs), "quantity":
        conv.quantity.name.lower(), "unit": conv.quantity.si_unit, "unit_in_file": raw.unit,
        "unit_source": "given (--unit)" if options.unit else "file",
        "conversion": conv.text if options.scale == 1.0
        else f"* {options.scale:.12g} (--scale) then {conv.text}",
        "rpm": rpm, "rpm_source": rpm_source, "n_samples": int(si.shape[1]),
    })
    return ImportedRecord(block=block, shaft=shaft, metadata=meta)
