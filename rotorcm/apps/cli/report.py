"""``rotorcm report``: write an HTML report with figures for a bag."""

from __future__ import annotations

import argparse
from pathlib import Path

from rotorcm.apps.cli._bagcli import bag_not_found, quiet_bag_warnings

HELP = "write an HTML report with figures for a bag"
DESCRIPTION = """\
Write DIR/report.html with the figures of one bag (PNG files beside it, or embedded
with --embed): (a) time history, (b) amplitude spectrum, (c) orbit, (d) Poincaré
section of the chosen probe, phase portraits, log spectrum with every kinematic line,
envelope spectrum with defect frequencies, full spectrum, waterfall; the analyzer's
diagnosis with evidence and confidence, the labelled peak table, and the bag's
simulation parameters or import metadata. A figure the data cannot support (an orbit
from one accelerometer, a section without keyphasor) is listed with the reason.

Given sweep data instead of a bag (a `rotorcm study run` results directory, or a
.npz/.csv sweep file), it draws DIR/bifurcation.png: Poincaré samples against the
first swept parameter, one panel per combination of the other swept parameters.

examples:
  rotorcm report bags/healthy -o out/healthy
  rotorcm report cwru_105 -o out/ir --bearing skf6205 --rpm 1797
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm report``."""
    from rotorcm.apps.report.build import Probe
    from rotorcm.bearings import available_presets

    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file (or sweep "
                        "data: study results directory, .npz, .csv)")
    parser.add_argument("-o", "--out", metavar="DIR", required=True,
                        help="output directory (created; report files are overwritten)")
    parser.add_argument("--channel", metavar="NAME",
                        help="channel to analyse and show (default <probe>_x, else the first)")
    parser.add_argument("--probe", choices=[p.value for p in Probe], default=None,
                        help="x-y probe pair of the seed figures (default disc, else the "
                             "first <name>_x/<name>_y pair of the record)")
    parser.add_argument("--bearing", metavar="PRESET", choices=available_presets(),
                        help="bearing preset overriding the bag's "
                             f"({', '.join(available_presets())})")
    parser.add_argument("--rpm", type=float, metavar="RPM",
                        help="shaft speed (rev/min) overriding the bag's keyphasor/speed")
    parser.add_argument("--embed", action="store_true",
                        help="embed the PNGs in the HTML file (one self-contained file)")


def validate(args: argparse.Namespace) -> str | None:
    """The bag must exist, the output must not be a file, rpm must be positive."""
    if problem := bag_not_found(args.bag):
        return problem
    if Path(args.out).exists() and not Path(args.out).is_dir():
        return f"output {args.out} exists and is not a directory"
    if args.rpm is not None and not args.rpm > 0:
        return f"--rpm must be > 0 rev/min, got {args.rpm}"
    return None


def run(args: argparse.Namespace) -> int:
    """Write the report; a corrupt bag, a missing speed or an output directory that cannot
    be created or written raises a RotorcmError (exit 1); a directory this run created is
    removed again when it fails."""
    from rotorcm.apps.cli._output import output_dir
    from rotorcm.apps.report.bifurcation import bifurcation_report, is_sweep_data
    from rotorcm.apps.report.build import Probe, ReportOptions, make_report

    if is_sweep_data(args.bag):
        with output_dir(args.out, what="report directory"):
            html, data = bifurcation_report(args.bag, args.out)
        print(f"wrote {html} (bifurcation diagram: {data.n_points} points, "
              f"{len(data.case_labels)} case(s))")
        return 0
    probe = None if args.probe is None else Probe(args.probe)
    opts = ReportOptions(probe=probe, channel=args.channel, bearing=args.bearing, rpm=args.rpm,
                         embed=args.embed)
    with output_dir(args.out, what="report directory"), quiet_bag_warnings():
        report = make_report(args.bag, args.out, opts)
    drawn = [f for f in report.figures if f.file]
    print(f"wrote {report.html} ({len(drawn)} of {len(report.figures)} figures)")
    for f in report.figures:
        if f.reason:
            print(f"  not drawn: {f.title}: {f.reason}")
    d = report.diagnosis
    if d is not None:
        faults = d.get("faults") or []
        verdict = "healthy" if not faults else ", ".join(
            f"{h['type']} ({h['confidence']:.2f})" for h in faults)  # type: ignore[union-attr]
        print(f"  diagnosis: {verdict}; motion {d['motion']}")
    for n in report.notes:
        print(f"  note: {n}")
    return 0
