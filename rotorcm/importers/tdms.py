"""Reader of National Instruments TDMS files, via npTDMS.

One group is one record: ``group`` names it, or the file has exactly one group holding
numeric channels. Every numeric channel of the group is a channel (``--channel`` selects).
The sample rate is 1/``wf_increment`` (the NI waveform property, s), the unit the
``unit_string`` property, the first sample's time ``wf_start_time``; channels that differ in
any of them, or in length, are refused. npTDMS warns (and reads on) when the last segment
is shorter than its header states: that truncation is an error here, not a shorter record.

References
----------
.. [1] National Instruments, *The NI TDMS File Format* (white paper); npTDMS,
   https://nptdms.readthedocs.io.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.importers.record import RawRecord, stack_channels

__all__ = ["read_tdms"]


class _Capture(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@contextlib.contextmanager
def _captured_warnings() -> Iterator[_Capture]:
    """npTDMS's warnings, collected instead of printed."""
    from nptdms.log import log_manager

    cap, parent = _Capture(), logging.getLogger("nptdms")
    level = log_manager.console_handler.level
    log_manager.console_handler.setLevel(logging.CRITICAL + 1)
    parent.addHandler(cap)
    try:
        yield cap
    finally:
        parent.removeHandler(cap)
        log_manager.console_handler.setLevel(level)


def _one(values: set, what: str, where: str) -> object:
    if len(values) > 1:
        msg = f"{where}: the channels differ in {what} ({', '.join(map(str, sorted(values)))})"
        raise SignalError(msg)
    return values.pop() if values else None


def read_tdms(path: str | Path, *, group: str | None = None) -> RawRecord:
    """Read one group of a TDMS file.

    Raises
    ------
    SignalError
        Not a TDMS file, truncated file, unknown or ambiguous group, no numeric channel,
        channels that differ in length, increment or unit.
    """
    from nptdms import TdmsFile

    p = Path(path)
    try:
        with _captured_warnings() as cap:
            f = TdmsFile.read(str(p))
    except (ValueError, OSError, KeyError, EOFError, IndexError, UnicodeDecodeError) as exc:
        msg = f"cannot read {p.name} as a TDMS file: {exc}"
        raise SignalError(msg) from None
    short = [m for m in cap.messages if "less data than expected" in m or "not a multiple" in m]
    if short:
        msg = f"{p.name} is truncated: {short[0]}"
        raise SignalError(msg)

    def numeric(g) -> list:
        return [c for c in g.channels() if np.asarray(c[:]).dtype.kind in "iuf"]

    groups = {g.name: g for g in f.groups()}
    if group is not None:
        if group not in groups:
            msg = f"{p.name} has no group {group!r}; it holds {', '.join(groups) or 'none'}"
            raise SignalError(msg)
        name = group
    else:
        usable = [n for n, g in groups.items() if numeric(g)]
        if len(usable) != 1:
            msg = (f"{p.name} holds {len(usable)} groups with numeric channels"
                   f"{' (' + ', '.join(usable) + ')' if usable else ''}: pass --group NAME")
            raise SignalError(msg)
        name = usable[0]
    chans = numeric(groups[name])
    where = f"{p.name} group {name}"
    if not chans:
        msg = f"{where} holds no numeric channel"
        raise SignalError(msg)
    names = [c.name for c in chans]
    samples = stack_channels([np.asarray(c[:], dtype=np.float64) for c in chans], names, where)
    inc = _one({float(c.properties["wf_increment"]) for c in chans
                if "wf_increment" in c.properties}, "wf_increment", where)
    if inc is not None and len([c for c in chans if "wf_increment" in c.properties]) < len(chans):
        msg = f"{where}: some channels lack wf_increment"
        raise SignalError(msg)
    unit = _one({str(c.properties["unit_string"]).strip() for c in chans
                 if str(c.properties.get("unit_string", "")).strip()}, "unit_string", where)
    starts = {c.properties["wf_start_time"] for c in chans if "wf_start_time" in c.properties}
    stamp = None
    if len(starts) == 1:
        t0 = int(np.datetime64(starts.pop(), "ns").astype(np.int64))
        stamp = t0 if t0 > 0 else None  # NI's "not set" is 1904-01-01, before the epoch
    if inc is not None and not float(inc) > 0:  # type: ignore[arg-type]
        msg = f"{where}: wf_increment {inc} s is not > 0"
        raise SignalError(msg)
    return RawRecord(samples=samples, channel_names=tuple(names),
                     sample_rate_hz=None if inc is None else 1.0 / float(inc),  # type: ignore[arg-type]
                     unit=unit if isinstance(unit, str) else None, stamp_ns=stamp,
                     metadata={"source": "tdms", "format": "tdms", "file": p.name,
                               "group": name, "sample_rate_source": "wf_increment"})
