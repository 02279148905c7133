"""``rotorcm import``: import a measured record (.mat) into a bag."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "import a measured record (.mat) into a bag"
DESCRIPTION = """Import a CWRU bearing-data .mat file into a rosbag2 MCAP bag.

The channel is taken by the variable name built from the file number (X<nnn>_DE_time ...),
the rpm from X<nnn>RPM (override with --rpm), the sample rate from the file name (12k/48k
prefix; 48 kHz for the normal baselines 97-100) or --sample-rate. Samples are converted from
g to m/s^2 (--keep-g keeps g). Topics: <namespace>/vibration/acceleration and
<namespace>/shaft/reference; import metadata in custom_data "rotorcm.import".

example: rotorcm import 12k_Drive_End_IR007_0_105.mat --out ir007 --channel DE"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm import``."""
    parser.add_argument("file", metavar="FILE.mat", help="CWRU .mat file")
    parser.add_argument("--out", required=True, metavar="BAG", help="bag directory to create")
    parser.add_argument("--channel", default="DE", choices=("DE", "FE", "BA"),
                        help="accelerometer: drive end, fan end or base (default DE)")
    parser.add_argument("--rpm", type=float, default=None,
                        help="shaft speed (rev/min); default the value stored in the file")
    parser.add_argument("--sample-rate", type=float, default=None, dest="sample_rate_hz",
                        help="sample rate (Hz) if the file name does not tell it")
    parser.add_argument("--bearing", default="skf6205",
                        help="bearing preset recorded with the data (default skf6205)")
    parser.add_argument("--keep-g", action="store_true", help="keep samples in g")
    parser.add_argument("--namespace", default="", help="topic prefix, e.g. /cwru")
    parser.add_argument("--block-s", type=float, default=0.1,
                        help="length of one VibrationChunk message (s, default 0.1)")


def validate(args: argparse.Namespace) -> str | None:
    """Input must exist, output must not; numbers positive; preset known."""
    from rotorcm.bearings import available_presets

    if not Path(args.file).is_file():
        return f"no such file: {args.file}"
    if Path(args.out).exists():
        return f"output bag {args.out} already exists"
    for name in ("rpm", "sample_rate_hz", "block_s"):
        v = getattr(args, name)
        if v is not None and not v > 0:
            return f"--{name.replace('_hz', '').replace('_', '-')} must be > 0, got {v}"
    if args.bearing not in available_presets():
        return f"unknown bearing preset {args.bearing!r}: valid {', '.join(available_presets())}"
    return None


def run(args: argparse.Namespace) -> int:
    """Read the record and write the bag; prints a one-line summary."""
    from rotorcm.apps.cli._output import new_output
    from rotorcm.importers.bag import write_record_bag
    from rotorcm.importers.cwru import read_cwru

    rec = read_cwru(args.file, channel=args.channel, rpm=args.rpm,
                    sample_rate_hz=args.sample_rate_hz, bearing=args.bearing,
                    keep_g=args.keep_g)
    with new_output(args.out):  # a failed write leaves no bag behind
        n = write_record_bag(args.out, rec.block, rec.shaft, rec.metadata,
                             namespace=args.namespace, block_s=args.block_s)
    m = rec.metadata
    print(f"imported {m['file']}:{m['variable']} ({m['sample_rate_hz']:.0f} Hz, "
          f"{rec.block.duration_s:.2f} s, {rec.rpm:.0f} rpm, unit {m['unit']}, bearing "
          f"{m['bearing']}) -> {args.out} ({n} messages)")
    return 0
