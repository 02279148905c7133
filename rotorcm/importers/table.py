"""Reader of delimited text (CSV): one column per channel, an optional header row of names.

The delimiter (``,``, ``;``, tab or blanks) is detected by :class:`csv.Sniffer`; lines
starting with ``#`` are comments. A first row that is not all numbers is the header (the
channel names; else ``ch0``, ``ch1`` …). The sample rate is ``--sample-rate``; without it, a
first column named ``time``, ``t``, ``time_s`` or ``time (s)`` gives it (evenly spaced, in
seconds) and is not a channel. Cells that are not numbers and rows of another length are
refused with their row and column (numpy.loadtxt's message).
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from rotorcm.errors import SignalError
from rotorcm.importers.record import RawRecord

__all__ = ["TIME_NAMES", "read_csv"]

#: header names of a time column (seconds)
TIME_NAMES = frozenset({"time", "t", "time_s", "time(s)", "time[s]", "seconds", "s"})


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _delimiter(sample: str) -> str | None:
    try:
        return csv.Sniffer().sniff(sample, delimiters=",;\t ").delimiter
    except csv.Error:
        return None if re.search(r"[,;\t]", sample) is None else ","


def _first_bad_line(body: list[tuple[int, str]], sep: str | None) -> str | None:
    """Where and why the rows are not one table of numbers (error path only)."""
    width = None
    for lineno, line in body:
        cells = [c.strip() for c in (line.split(sep) if sep else line.split())]
        width = len(cells) if width is None else width
        if len(cells) != width:
            return f"line {lineno} holds {len(cells)} columns, the rows before it {width}"
        for k, c in enumerate(cells, start=1):
            if not _is_number(c):
                return f"line {lineno}, column {k}: {c!r} is not a number"
    return None


def read_csv(path: str | Path, *, sample_rate_given: bool = False) -> RawRecord:
    """Read a delimited text file.

    Parameters
    ----------
    path : path
    sample_rate_given : bool
        The user passes the rate (a time column is then a channel like any other).

    Raises
    ------
    SignalError
        Not text, no data row, a non-numeric cell, rows of different lengths, an uneven or
        non-increasing time column.
    """
    p = Path(path)
    try:
        text = p.read_text("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"cannot read {p.name} as text: {exc}"
        raise SignalError(msg) from None
    numbered = [(k, ln) for k, ln in enumerate(text.splitlines(), start=1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    lines = [ln for _, ln in numbered]
    if not lines:
        msg = f"{p.name} holds no data row"
        raise SignalError(msg)
    delim = _delimiter("\n".join(lines[:20]))
    first = next(csv.reader([lines[0]], delimiter=delim or " ", skipinitialspace=True))
    first = [c.strip() for c in first if c.strip() or delim not in (None, " ")]
    header = not all(_is_number(c) for c in first)
    body = numbered[1:] if header else numbered
    if not body:
        msg = f"{p.name} holds a header but no data row"
        raise SignalError(msg)
    sep = None if delim == " " else delim
    try:
        data = np.loadtxt(io.StringIO("\n".join(ln for _, ln in body)), delimiter=sep,
                          ndmin=2, dtype=np.float64)
    except ValueError as exc:
        raise SignalError(f"{p.name}: {_first_bad_line(body, sep) or exc}") from None
    names = first if header else [f"ch{k}" for k in range(data.shape[1])]
    if len(names) != data.shape[1]:
        msg = (f"{p.name}: the header names {len(names)} columns, the rows hold "
               f"{data.shape[1]}")
        raise SignalError(msg)
    meta: dict[str, object] = {"source": "csv", "format": "csv", "file": p.name,
                               "delimiter": delim or " ", "header": header}
    fs = None
    if header and not sample_rate_given and names[0].strip().lower().replace(" ", "") in TIME_NAMES:
        t = data[:, 0]
        dt = np.diff(t)
        if t.size < 2 or not np.all(dt > 0) or float(np.ptp(dt)) > 1e-3 * float(np.mean(dt)):
            msg = f"{p.name}: time column {names[0]!r} is not evenly increasing"
            raise SignalError(msg)
        fs = (t.size - 1) / float(t[-1] - t[0])
        meta["sample_rate_source"] = f"time column {names[0]!r}"
        data, names = data[:, 1:], names[1:]
    return RawRecord(samples=np.ascontiguousarray(data.T), channel_names=tuple(names),
                     sample_rate_hz=fs, unit=None, metadata=meta)
