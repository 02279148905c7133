"""``rotorcm import`` formats: detection from magic bytes and extension, and one entry point.

========  ===========================================  ================================
format    detected by                                  reader
========  ===========================================  ================================
cwru      .mat named ``…<number>.mat`` holding          :func:`~rotorcm.importers.cwru.read_cwru`
          ``X<nnn>_DE_time`` (no ``--variable``)
mat       ``MATLAB`` header text, or ``.mat``           :func:`~rotorcm.importers.matfile.read_mat`
uff       first line ``-1`` then a data-set number,     :func:`~rotorcm.importers.uff.read_uff`
          or ``.uff``/``.unv``/``.uf``
tdms      ``TDSm`` lead-in, or ``.tdms``                 :func:`~rotorcm.importers.tdms.read_tdms`
wav       ``RIFF…WAVE``/``RF64``/``fLaC``, or           :func:`~rotorcm.importers.wav.read_wav`
          ``.wav``/``.flac``
csv       ``.csv``/``.tsv``/``.txt``, or other text      :func:`~rotorcm.importers.table.read_csv`
========  ===========================================  ================================

The content wins over the extension (a TDMS file named ``.dat`` is TDMS). A file that is
neither is refused with what was looked for.
"""

from __future__ import annotations

import enum
import re
from pathlib import Path

from rotorcm.errors import SignalError
from rotorcm.importers.record import ImportedRecord, ImportOptions, RawRecord, finish

__all__ = ["Format", "detect_format", "read_record"]


class Format(enum.Enum):
    """Input formats of ``rotorcm import``."""

    AUTO = "auto"
    CWRU = "cwru"
    MAT = "mat"
    UFF = "uff"
    TDMS = "tdms"
    WAV = "wav"
    CSV = "csv"


_EXTENSIONS = {".mat": Format.MAT, ".uff": Format.UFF, ".unv": Format.UFF, ".uf": Format.UFF,
               ".tdms": Format.TDMS, ".wav": Format.WAV, ".flac": Format.WAV,
               ".csv": Format.CSV, ".tsv": Format.CSV, ".txt": Format.CSV}


def _magic(path: Path) -> Format | None:
    with path.open("rb") as fh:
        head = fh.read(256)
    if head.startswith(b"MATLAB"):
        return Format.MAT
    if head.startswith(b"TDSm"):
        return Format.TDMS
    if (head[:4] in (b"RIFF", b"RF64") and head[8:12] == b"WAVE") or head.startswith(b"fLaC"):
        return Format.WAV
    lines = head.decode("latin-1").splitlines()
    if len(lines) >= 2 and lines[0].strip() == "-1" and re.fullmatch(r"\d+b?.*",
                                                                     lines[1].strip()):
        return Format.UFF
    return None


def _is_cwru(path: Path) -> bool:
    """A CWRU record: the file number's ``X<nnn>_DE_time`` is among the variables."""
    from scipy.io import whosmat

    from rotorcm.importers.cwru import file_number

    try:
        number = file_number(path)
        names = {w[0] for w in whosmat(str(path))}
    except Exception:  # unreadable here: the mat reader reports it properly
        return False
    return f"X{number:03d}_DE_time" in names


def detect_format(path: str | Path, *, variable: str | None = None) -> tuple[Format, str]:
    """(format, how it was recognised) of ``path``.

    Raises
    ------
    SignalError
        The content and the extension name no known format.
    """
    p = Path(path)
    by_magic = _magic(p)
    by_ext = _EXTENSIONS.get(p.suffix.lower())
    fmt, how = ((by_magic, "content") if by_magic is not None
                else (by_ext, f"extension {p.suffix}") if by_ext is not None else (None, ""))
    if fmt is None:
        msg = (f"cannot tell the format of {p.name} (not MATLAB, TDMS, WAV/FLAC or UFF by its "
               "content, extension not .mat/.uff/.unv/.tdms/.wav/.flac/.csv/.txt): pass "
               "--format")
        raise SignalError(msg)
    if fmt is Format.MAT and variable is None and _is_cwru(p):
        return Format.CWRU, f"{how}; CWRU variables X<nnn>_DE_time"
    return fmt, how


def _cwru(path: Path, options: ImportOptions, *, channel: str, keep_g: bool,
          bearing: str) -> ImportedRecord:
    from rotorcm.importers.cwru import read_cwru

    if options.unit is not None or options.quantity is not None or options.scale != 1.0:
        msg = ("--unit, --quantity and --scale do not apply to a CWRU record (accelerations in "
               "g, converted to m/s^2; --keep-g keeps g); to import a variable as it is, use "
               "--format mat --variable NAME")
        raise SignalError(msg)
    rec = read_cwru(path, channel=channel, rpm=options.rpm,
                    sample_rate_hz=options.sample_rate_hz, bearing=bearing, keep_g=keep_g,
                    stamp_ns=options.stamp_ns)
    return ImportedRecord(block=rec.block, shaft=rec.shaft, metadata=dict(rec.metadata))


def read_record(path: str | Path, options: ImportOptions | None = None, *,
                fmt: Format = Format.AUTO, cwru_channel: str = "DE", keep_g: bool = False,
                bearing: str = "skf6205") -> ImportedRecord:
    """Read a measured record of any supported format into SI core records.

    Parameters
    ----------
    path : path
        The file.
    options : ImportOptions
        Unit, quantity, speed, rate, channel selection, MAT variable, TDMS group, scale.
    fmt : Format
        ``AUTO`` detects it (:func:`detect_format`).
    cwru_channel, keep_g, bearing : str, bool, str
        CWRU reader options (accelerometer DE/FE/BA, keep g, bearing recorded).

    Returns
    -------
    ImportedRecord
        Metadata carry ``format`` and ``format_source`` besides each reader's entries.

    Raises
    ------
    SignalError
        Missing file, unknown format, malformed content (each reader's errors).
    ParameterError
        Bad option values (unit, quantity, channel).
    NotAvailableError
        MATLAB v7.3 files.
    """
    from rotorcm.importers.matfile import read_mat
    from rotorcm.importers.table import read_csv
    from rotorcm.importers.tdms import read_tdms
    from rotorcm.importers.uff import read_uff
    from rotorcm.importers.wav import read_wav

    opts = options or ImportOptions()
    p = Path(path)
    if not p.is_file():
        msg = f"no such file: {p}"
        raise SignalError(msg)
    how = "--format"
    if fmt is Format.AUTO:
        fmt, how = detect_format(p, variable=opts.variable)
    if opts.variable is not None and fmt is not Format.MAT:
        msg = f"--variable applies to MATLAB files, and {p.name} is read as {fmt.value}"
        raise SignalError(msg)
    if opts.group is not None and fmt is not Format.TDMS:
        msg = f"--group applies to TDMS files, and {p.name} is read as {fmt.value}"
        raise SignalError(msg)
    if fmt is Format.CWRU:
        rec = _cwru(p, opts, channel=cwru_channel, keep_g=keep_g, bearing=bearing)
        rec.metadata["format_source"] = how
        return rec
    raw: RawRecord
    if fmt is Format.MAT:
        raw = read_mat(p, variable=opts.variable)
    elif fmt is Format.UFF:
        raw = read_uff(p)
    elif fmt is Format.TDMS:
        raw = read_tdms(p, group=opts.group)
    elif fmt is Format.WAV:
        raw = read_wav(p)
    else:
        raw = read_csv(p, sample_rate_given=opts.sample_rate_hz is not None)
    rec = finish(raw, opts, where=p.name)
    rec.metadata["format_source"] = how
    return rec
