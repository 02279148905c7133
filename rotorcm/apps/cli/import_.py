"""``rotorcm import``: import a measured record (UFF, TDMS, WAV, CSV, MAT, CWRU) into a bag."""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

HELP = "import a measured record (UFF 58, TDMS, WAV, CSV, MATLAB, CWRU .mat) into a bag"
DESCRIPTION = """Import a measured vibration record into a rosbag2 MCAP bag (SI samples).

Formats (--format, default auto: from the file's content, else its extension):
  uff   Universal File Format type-58 time records (one data set per channel; unit and
        quantity from the ordinate label and data type)        .uff .unv .uf
  tdms  National Instruments TDMS: one group (--group if several), rate 1/wf_increment,
        unit from unit_string                                  .tdms
  wav   WAV/FLAC: PCM is read as the fraction of full scale; --unit is required and
        --scale gives the full-scale value in that unit        .wav .flac
  csv   one column per channel, a header row for the names; --sample-rate (or a first
        column named time/t/time_s in seconds)                 .csv .tsv .txt
  mat   any MATLAB v4-v7 file: --variable NAME, or NAME.FIELD of a struct (bearing.gs);
        rate from --sample-rate or a sibling sr/fs field; v7.3 (HDF5) needs h5py
  cwru  a CWRU bearing-data .mat (X<nnn>_DE_time ...; auto-detected): --channel DE/FE/BA,
        rpm from X<nnn>RPM, rate from the 12k/48k name prefix, g -> m/s^2 (--keep-g keeps g)

Units: --unit converts to SI (g, mg, m/s^2, mm/s, in/s, m/s, um, mm, mil, N, lbf, ...) and
implies --quantity; without --unit the file's unit is used, and a file that states none
(wav, csv, mat) is refused. --scale multiplies the stored numbers first (a sensitivity or
full scale). --rpm gives the shaft speed; without it (and without one in the file) the bag
has no shaft/reference topic and `rotorcm analyze --rpm` is needed.

Topics: <namespace>/vibration/<quantity> and <namespace>/shaft/reference; what was read and
assumed (rate and unit sources, conversion, bearing geometry) in custom_data "rotorcm.import".
An existing output is never replaced unless --force, and then only a bag written by
`rotorcm import` (the new bag is written beside it first).

examples:
  rotorcm import 12k_Drive_End_IR007_0_105.mat --out ir007
  rotorcm import run3.uff --out run3 --rpm 1480 --bearing 6306
  rotorcm import baseline_1.mat --variable bearing.gs --unit g --rpm 1500 --out mfpt1 \\
      --bearing nice.toml
  rotorcm import probe.csv --sample-rate 25600 --unit um --channel x,y --out probes"""

_FORMATS = ("auto", "cwru", "mat", "uff", "tdms", "wav", "csv")
_QUANTITIES = ("displacement", "velocity", "acceleration", "force")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm import``."""
    parser.add_argument("file", metavar="FILE", help="measured record (see formats above)")
    parser.add_argument("--out", required=True, metavar="BAG", help="bag directory to create")
    parser.add_argument("--force", action="store_true",
                        help="replace --out if it is a bag written by rotorcm import")
    parser.add_argument("--format", default="auto", choices=_FORMATS,
                        help="input format (default auto: content, then extension)")
    parser.add_argument("--variable", default=None, metavar="NAME[.FIELD]",
                        help="MATLAB variable or struct field (e.g. bearing.gs)")
    parser.add_argument("--group", default=None, help="TDMS group")
    parser.add_argument("--channel", default=None, metavar="NAMES",
                        help="CWRU: DE, FE or BA (default DE); other formats: comma-separated "
                             "channels to import (default all)")
    parser.add_argument("--quantity", default=None, choices=_QUANTITIES,
                        help="measured quantity (default: implied by the unit, or the file's)")
    parser.add_argument("--unit", default=None,
                        help="unit of the stored samples, converted to SI (g, m/s^2, mm/s, um ...)")
    parser.add_argument("--scale", type=float, default=1.0,
                        help="multiply the stored numbers by this first (default 1)")
    parser.add_argument("--rpm", type=float, default=None,
                        help="shaft speed (rev/min); default the value stored in the file")
    parser.add_argument("--sample-rate", type=float, default=None, dest="sample_rate_hz",
                        help="sample rate (Hz) if the file does not tell it (or to override)")
    parser.add_argument("--bearing", default=None, metavar="NAME|FILE",
                        help="bearing recorded with the data: preset, catalogue designation or "
                             "TOML file (default skf6205 for CWRU records, else none)")
    parser.add_argument("--keep-g", action="store_true", help="CWRU: keep samples in g")
    parser.add_argument("--namespace", default="", help="topic prefix, e.g. /cwru")
    parser.add_argument("--block-s", type=float, default=0.1,
                        help="length of one VibrationChunk message (s, default 0.1)")


def validate(args: argparse.Namespace) -> str | None:
    """Input must exist; output must not (unless --force); numbers positive; bearing known."""
    from rotorcm.bearing_catalog import resolve_bearing
    from rotorcm.errors import RotorcmError

    if not Path(args.file).is_file():
        return f"no such file: {args.file}"
    out = Path(args.out)
    if (out.exists() or out.is_symlink()) and not args.force:
        return (f"output bag {args.out} already exists (pass --force to replace a bag written "
                "by rotorcm import)")
    for name in ("rpm", "sample_rate_hz", "block_s"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v > 0):
            return f"--{name.replace('_hz', '').replace('_', '-')} must be > 0, got {v}"
    if not (math.isfinite(args.scale) and args.scale != 0):
        return f"--scale must be a finite number other than 0, got {args.scale}"
    if args.bearing is not None:
        try:
            resolve_bearing(args.bearing)
        except RotorcmError as exc:
            return str(exc)
    return None


def _options(args: argparse.Namespace, cwru: bool):
    from rotorcm.importers.record import ImportOptions
    from rotorcm.signals import Quantity

    channels = () if cwru or not args.channel else tuple(
        c.strip() for c in args.channel.split(","))
    return ImportOptions(
        quantity=Quantity[args.quantity.upper()] if args.quantity else None, unit=args.unit,
        rpm=args.rpm, sample_rate_hz=args.sample_rate_hz, channels=channels,
        variable=args.variable, group=args.group, scale=args.scale)


def _replace_check(out: Path) -> None:
    from rotorcm.apps.cli._output import OutputError, replaceable_bag
    from rotorcm.bag.keys import IMPORT_KEY

    reason = replaceable_bag(out, marker=IMPORT_KEY)
    if reason:
        msg = f"--force does not replace {out}: {reason}"
        raise OutputError(msg)


def run(args: argparse.Namespace) -> int:
    """Read the record and write the bag; prints a one-line summary."""
    from rotorcm.apps.cli._output import new_output, remove_replaced
    from rotorcm.bearing_catalog import GEOMETRY_KEY, load_bearing
    from rotorcm.importers.bag import write_record_bag
    from rotorcm.importers.formats import Format, detect_format, read_record

    fmt = Format(args.format)
    how = "--format"
    if fmt is Format.AUTO:
        fmt, how = detect_format(args.file, variable=args.variable)
    cwru = fmt is Format.CWRU
    bearing = args.bearing or ("skf6205" if cwru else None)
    rec = read_record(args.file, _options(args, cwru), fmt=fmt,
                      cwru_channel=args.channel or "DE", keep_g=args.keep_g,
                      bearing=bearing or "skf6205")
    meta = rec.metadata
    meta["format_source"] = how
    meta["bearing"] = bearing
    if bearing is not None:
        meta[GEOMETRY_KEY] = load_bearing(bearing).as_dict()
    out = Path(args.out)
    replace = out.exists() or out.is_symlink()
    if replace:
        _replace_check(out)
    target = out.with_name(f".{out.name}.importing-{os.getpid()}") if replace else out
    with new_output(target):  # a failed write leaves no bag behind (and the old one intact)
        n = write_record_bag(target, rec.block, rec.shaft, meta, namespace=args.namespace,
                             block_s=args.block_s)
        if replace:
            remove_replaced(out)
            target.rename(out)
    b = rec.block
    speed = (f"{rec.rpm:.0f} rpm, {meta.get('rpm_source')}" if rec.rpm is not None
             else "no shaft speed (pass --rpm to rotorcm analyze)")
    what = f":{meta['variable']}" if "variable" in meta else ""
    print(f"imported {meta.get('file')}{what} as {fmt.value} ({how}): "
          f"{', '.join(b.channel_names)}; {b.sample_rate_hz:g} Hz "
          f"({meta.get('sample_rate_source', 'file')}), {b.duration_s:.2f} s; "
          f"{b.quantity.name.lower()}, {meta.get('conversion')}; {speed}; bearing "
          f"{bearing or 'none'} -> {args.out} ({n} messages)")
    if meta.get("skipped_datasets"):
        print(f"note: {meta['skipped_datasets']} data sets that are no time record were skipped",
              file=sys.stderr)
    return 0
