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

With --fit, the two most confident hypotheses are sized by fitting the machine's simulator
(as `rotorcm analyze --fit`, docs/fault_size.md), the faults are ordered by
confidence x fit weight, the diagnosis table gives each size with its 90 % interval and
misfit (unbalance also as its ISO 21940-11 balance quality grade), and DIR/fit_<type>.png
shows the measured and the best-fit simulated spectra overlaid with the evidence lines
marked. The machine model is the bag's own simulator parameters, or --machine FILE (a
machine file of `rotorcm calibrate`; --machine-file FILE when --machine names the trend
page's machine); a measured record without one gets no overlay, and the report says why.

With --trend-db FILE --machine ID it also writes DIR/trend.html: velocity RMS against time
over the ISO 20816 zones with the alarm limits, and the windows' table (BAG may then be left
out; `rotorcm trend` fills the store).

examples:
  rotorcm report bags/healthy -o out/healthy
  rotorcm report --trend-db trend.sqlite --machine pump-7 -o out/pump-7
  rotorcm report cwru_105 -o out/ir --bearing skf6205 --rpm 1797
  rotorcm report bags/inner_waviness -o out/iw --fit [--machine machine.toml]
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm report``."""
    from rotorcm.apps.report.build import Probe
    from rotorcm.bearings import available_presets

    parser.add_argument("bag", metavar="BAG", nargs="?", default=None,
                        help="bag directory or .mcap file (or sweep data: study results "
                        "directory, .npz, .csv); optional with --trend-db")
    parser.add_argument("-o", "--out", metavar="DIR", required=True,
                        help="output directory (created; report files are overwritten)")
    parser.add_argument("--channel", metavar="NAME",
                        help="channel to analyse and show (default <probe>_x, else the first)")
    parser.add_argument("--probe", choices=[p.value for p in Probe], default=None,
                        help="x-y probe pair of the seed figures (default disc, else the "
                             "first <name>_x/<name>_y pair of the record)")
    parser.add_argument("--bearing", metavar="NAME|FILE",
                        help="bearing overriding the bag's: a preset "
                             f"({', '.join(available_presets())}), a catalogue designation "
                             "(e.g. 6205; rotorcm bearing list) or a TOML file")
    parser.add_argument("--rpm", type=float, metavar="RPM",
                        help="shaft speed (rev/min) overriding the bag's keyphasor/speed")
    parser.add_argument("--embed", action="store_true",
                        help="embed the PNGs in the HTML file (one self-contained file)")
    parser.add_argument("--fit", action="store_true",
                        help="size the top hypotheses by fitting the machine's simulator and "
                             "overlay the measured and best-fit simulated spectra (a few "
                             "seconds per hypothesis)")
    parser.add_argument("--machine-file", metavar="MACHINE_TOML", default=None,
                        help="machine file of `rotorcm calibrate` for --fit (default: the "
                             "bag's own simulator parameters; --machine FILE does the same "
                             "when there is no --trend-db)")
    from rotorcm.apps.cli.trend import add_alarm_arguments

    trend = parser.add_argument_group("trend page (issue 19)")
    trend.add_argument("--trend-db", metavar="FILE", default=None,
                       help="trend store: add DIR/trend.html of --machine")
    trend.add_argument("--machine", metavar="ID|FILE", default=None,
                       help="machine of the trend page; with --fit and no --trend-db, the "
                            "machine file of --fit (as `rotorcm analyze --fit --machine`)")
    add_alarm_arguments(trend)  # type: ignore[arg-type]  # an argument group adds alike


def validate(args: argparse.Namespace) -> str | None:
    """The bag must exist, the output must not be a file, rpm must be positive."""
    if args.bag is None and args.trend_db is None:
        return "give a BAG, or --trend-db FILE --machine ID"
    if args.trend_db is not None:
        if not args.machine:
            return "--trend-db needs --machine ID"
        if not Path(args.trend_db).is_file():
            return f"trend store not found: {args.trend_db}"
    if args.bag is not None and (problem := bag_not_found(args.bag)):
        return problem
    if Path(args.out).exists() and not Path(args.out).is_dir():
        return f"output {args.out} exists and is not a directory"
    if args.rpm is not None and not args.rpm > 0:
        return f"--rpm must be > 0 rev/min, got {args.rpm}"
    return _validate_fit(args)


def _validate_fit(args: argparse.Namespace) -> str | None:
    """The machine file of --fit (``--machine-file``, or ``--machine`` without --trend-db)
    must be readable; it is kept as ``args.fit_machine_file``."""
    from rotorcm.apps.calibrate import read_machine_file
    from rotorcm.errors import ParameterError

    machine_file = args.machine_file
    if args.fit and args.trend_db is None and args.machine is not None:
        if machine_file is not None:
            return "give the machine file of --fit once: --machine FILE or --machine-file FILE"
        machine_file = args.machine
    if machine_file is not None and not args.fit:
        return "--machine-file is the machine model of --fit: give --fit too"
    if args.fit and args.bag is None:
        return "--fit needs a BAG"
    if machine_file is not None:
        try:
            read_machine_file(machine_file)
        except ParameterError as exc:
            return str(exc)
    args.fit_machine_file = machine_file
    return None


def run(args: argparse.Namespace) -> int:
    """Write the report; a corrupt bag, a missing speed or an output directory that cannot
    be created or written raises a RotorcmError (exit 1); a directory this run created is
    removed again when it fails.

    Raises
    ------
    RotorcmError
        Unreadable bag or output, no speed, or --fit given sweep data.
    """
    from rotorcm.apps.cli._output import output_dir
    from rotorcm.apps.report.bifurcation import bifurcation_report, is_sweep_data
    from rotorcm.apps.report.build import Probe, ReportOptions, make_report

    if args.bag is None:
        with output_dir(args.out, what="report directory"):
            print(f"wrote {_trend_page(args, None)}")
        return 0
    if is_sweep_data(args.bag):
        if args.fit:
            from rotorcm.errors import RotorcmError

            msg = f"{args.bag} is sweep data, not a bag: --fit sizes the faults of a bag"
            raise RotorcmError(msg)
        with output_dir(args.out, what="report directory"):
            html, data = bifurcation_report(args.bag, args.out)
        print(f"wrote {html} (bifurcation diagram: {data.n_points} points, "
              f"{len(data.case_labels)} case(s))")
        return 0
    probe = None if args.probe is None else Probe(args.probe)
    opts = ReportOptions(probe=probe, channel=args.channel, bearing=args.bearing, rpm=args.rpm,
                         embed=args.embed, fit=args.fit,
                         machine_file=getattr(args, "fit_machine_file", None))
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
        for h in faults:  # type: ignore[union-attr]
            if "size_text" in h:
                print(f"  fit: {h['type']}: {h['size_text']}, misfit {h['misfit']:.2f}")
    for n in report.notes:
        print(f"  note: {n}")
    if args.trend_db is not None:
        print(f"wrote {_trend_page(args, report.html)}")
    return 0


def _trend_page(args: argparse.Namespace, report_html: Path | None) -> Path:
    """Write DIR/trend.html (and link it from the bag report)."""
    from rotorcm.apps.cli.trend import alarm_configs, history_alarms, velocity_alarms
    from rotorcm.apps.report.trendpage import link_trend_page, write_trend_page
    from rotorcm.errors import RotorcmError
    from rotorcm.iso20816 import zone_limits
    from rotorcm.trend.store import TrendStore

    with TrendStore(args.trend_db) as store:
        rows = store.rows(args.machine)
        if not rows:
            msg = (f"no rows of machine {args.machine!r} in {args.trend_db} (machines: "
                   f"{', '.join(store.machines()) or 'none'})")
            raise RotorcmError(msg)
    cfgs = alarm_configs(args)
    page = write_trend_page(args.out, args.machine, rows, history_alarms(rows, cfgs),
                            velocity_alarms(rows, cfgs), cfgs["velocity_rms_mm_s"],
                            zone_limits(args.machine_group, args.foundation),
                            db=args.trend_db)
    if report_html is not None:
        link_trend_page(report_html)
    return page
