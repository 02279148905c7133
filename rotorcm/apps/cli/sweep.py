"""``rotorcm sweep``: bifurcation data of the ball-bearing rotor over a parameter sweep."""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

HELP = "compute bifurcation data over a parameter sweep"
DESCRIPTION = (
    "Sweep one parameter of the ball-bearing rotor (any --set key, or speed_rpm) over\n"
    "--steps values from --from to --to. At each value the model continues from the previous\n"
    "attractor, discards the transient and records >= 100 Poincaré samples of the disc\n"
    "(keyphasor section with unbalance / inner faults, T_vc section otherwise). With\n"
    "--workers > 1 (or --scheduler) the range is split into contiguous segments (default one\n"
    "per worker, --segments to fix them), run as tasks on the Dask study engine; the numbers\n"
    "depend on --segments only (branches may jump at segment borders; --segments 1 for\n"
    "strict continuation).\n"
    "Writes OUT.npz and OUT.csv (value, point, disc_x_m, disc_y_m, disc_vx_m_per_s).\n"
    "Negative values need the = form: --from=-1e-6.\n\n"
    "Example: rotorcm sweep --param speed_rpm --from 500 --to 3000 --steps 26 "
    "--set eccentricity_m=0 --out sweep_speed --plot sweep_speed.png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm sweep``."""
    parser.description = DESCRIPTION
    parser.add_argument("--param", required=True, metavar="NAME",
                        help="flat parameter key (SI unit) or speed_rpm")
    parser.add_argument("--from", dest="start", type=float, required=True, metavar="A")
    parser.add_argument("--to", dest="stop", type=float, required=True, metavar="B")
    parser.add_argument("--steps", type=int, required=True, metavar="N",
                        help="number of values (>= 1), linearly spaced")
    parser.add_argument("--preset", default="jis6306", help="bearing/rotor preset")
    parser.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                        help="fixed parameter (repeatable; keys as in `rotorcm simulate --help`)")
    parser.add_argument("--points", type=int, default=100, help="Poincaré samples per value")
    parser.add_argument("--discard-rev", type=float, default=200.0,
                        help="transient discarded per value (shaft revolutions, at least 1 s)")
    parser.add_argument("--section", choices=["auto", "shaft", "vc"], default="auto")
    parser.add_argument("--segments", type=int, default=None,
                        help="contiguous continued segments (default: --workers)")
    parser.add_argument("--scheduler", default=None,
                        help="address of an existing Dask scheduler (default: embedded)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="processes (default: all cores)")
    parser.add_argument("--out", "-o", required=True, help="output path (.npz and .csv)")
    parser.add_argument("--plot", metavar="PNG", help="also write a bifurcation plot")


def validate(args: argparse.Namespace) -> str | None:
    """Syntax and ranges of the options (parameter values are checked by the model)."""
    bad = [s for s in args.sets if "=" not in s or not s.partition("=")[0].strip()]
    if bad:
        return f"--set expects KEY=VALUE, got {bad[0]!r}"
    if args.steps < 1:
        return f"--steps must be >= 1, got {args.steps}"
    if args.points < 1:
        return f"--points must be >= 1, got {args.points}"
    if args.workers < 1:
        return f"--workers must be >= 1, got {args.workers}"
    if not args.discard_rev >= 0:
        return f"--discard-rev must be >= 0, got {args.discard_rev}"
    if not (np.isfinite(args.start) and np.isfinite(args.stop)):
        return "--from and --to must be finite"
    return None


def run(args: argparse.Namespace) -> int:
    """Run the sweep, write the files, print a summary."""
    from rotor_sim_node.params import SimParams
    from rotorcm.apps.sweep import SectionKind, run_sweep, save_sweep

    fixed = {k.strip(): v.strip() for k, _, v in (s.partition("=") for s in args.sets)}
    base = SimParams.from_preset(args.preset, **fixed)
    values = np.linspace(args.start, args.stop, args.steps)
    param = args.param
    if param == "speed_rpm":
        param, values = "shaft_speed_hz", values / 60.0
    tty = sys.stderr.isatty()

    def progress(done: int, total: int) -> None:
        width = 30
        bar = "#" * (width * done // total) + "." * (width - width * done // total)
        sys.stderr.write(f"\r[{bar}] {done}/{total} values")
        if done == total or not tty:
            sys.stderr.write("\n")
        sys.stderr.flush()

    result = run_sweep(base, param, values, n_points=args.points,
                       discard_revolutions=args.discard_rev, section=SectionKind(args.section),
                       workers=args.workers, segments=args.segments,
                       scheduler=args.scheduler, progress=progress)
    files = save_sweep(result, args.out, plot=args.plot)
    rate = len(values) / max(result.elapsed_s, 1e-9) * 60.0
    print(f"swept {param} over {len(values)} values ({result.section.value} section, "
          f"{len(result.segments)} segment(s)) in {result.elapsed_s:.1f} s "
          f"({rate:.1f} values/min); wrote {', '.join(map(str, files))}")
    return 0
