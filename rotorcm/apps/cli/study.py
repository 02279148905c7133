"""``rotorcm study``: parameter studies on Dask (run, plot)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = "parameter studies (bifurcation diagrams, stability maps) on Dask distributed"
DESCRIPTION = """\
Run a study file (YAML; see docs/studies.md) and plot its results.

  rotorcm study run FILE                  embedded local cluster, one worker per core
  rotorcm study run FILE --workers 2      two local worker processes
  rotorcm study run FILE --scheduler tcp://host:8786   an existing Dask cluster
  rotorcm study run FILE --serial         in this process (no Dask)
  rotorcm study run FILE --resume         compute only the points still missing
  rotorcm study plot RESULTS -o map.png   bifurcation diagram (1-D) / stability map (2-D)
"""

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run", "validate"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm study run`` and ``rotorcm study plot``."""
    sub = parser.add_subparsers(dest="study_command", metavar="ACTION")
    r = sub.add_parser("run", help="compute the points of a study file",
                       description="Compute every (missing) point of a study file and write "
                       "the Parquet results dataset named by its 'output'.")
    r.add_argument("file", type=Path, help="study file (YAML)")
    r.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of an existing Dask scheduler (tcp://host:8786); default: "
                   "an embedded local cluster")
    r.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    r.add_argument("--resume", action="store_true",
                   help="continue existing results: compute only the missing points")
    r.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    r.add_argument("--output", type=Path, default=None, metavar="DIR",
                   help="results dataset (overrides the study file's output)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    p = sub.add_parser("plot", help="bifurcation diagram or stability map of results",
                       description="Bifurcation diagram of a 1-D study, stability map (motion "
                       "type per point, optionally an amplitude column) of a 2-D study.")
    p.add_argument("results", type=Path, help="results dataset (directory)")
    p.add_argument("-o", "--output", type=Path, required=True, help="image file (.png, .svg)")
    p.add_argument("--coordinate", default=None,
                   help="Poincaré coordinate of the bifurcation diagram (default: first kept)")
    p.add_argument("--amplitude", default=None, metavar="COLUMN",
                   help="also map this column in a 2-D study (e.g. disc_x_pp_m)")


def validate(args: argparse.Namespace) -> str | None:
    """Check argument combinations; returns a message or None."""
    cmd = getattr(args, "study_command", None)
    if cmd is None:
        return "give an action: rotorcm study run FILE | rotorcm study plot RESULTS -o PNG"
    if cmd == "run":
        from rotorcm.apps.cli._engine import engine_option_error

        conflict = engine_option_error(serial=args.serial, workers=args.workers,
                                       scheduler=args.scheduler)
        if conflict:
            return conflict
        if not args.file.is_file():
            return f"study file {args.file} not found"
    elif not args.results.is_dir():
        return f"results {args.results} not found (a directory written by 'rotorcm study run')"
    return None


def run(args: argparse.Namespace) -> int:
    """Run or plot a study."""
    if args.study_command == "plot":
        from rotorcm.apps.study.plot import plot_results

        out = plot_results(args.results, args.output, coordinate=args.coordinate,
                           amplitude=args.amplitude)
        print(f"wrote {out}")
        return 0
    from rotorcm.apps.study import ExecutorOptions, load_study, run_study

    spec = load_study(args.file, output=args.output)
    opts = ExecutorOptions(serial=args.serial, scheduler=args.scheduler, workers=args.workers)
    print(f"study {spec.name}: {spec.n_points} points in {spec.n_tasks} tasks "
          f"(shape {'×'.join(map(str, spec.shape))}, {spec.execution.points_per_task} points "
          f"per task) -> {spec.output}", file=sys.stderr)
    summary = run_study(spec, options=opts, resume=args.resume,
                        progress=not args.no_progress)
    print(summary.text(), file=sys.stderr)
    return 0
