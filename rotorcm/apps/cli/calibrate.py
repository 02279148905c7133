"""``rotorcm calibrate``: fit a healthy machine's simulator parameters to its record."""

from __future__ import annotations

import argparse
import sys

HELP = "fit a healthy machine's simulator parameters (gap, unbalance, damping, stiffness)"
DESCRIPTION = """Calibrate the machine model from a healthy record of the machine.

Starts from --preset (default: the bag's own simulator parameters, else jis6306) and fits
radial_gap_m, eccentricity_m, journal_damping_n_s_per_m and shaft_stiffness_n_per_m to the
mean positions, RMS, 1X and VC harmonic levels: the shaft stiffness from the disc's static
sag, the gap from the journals' mean drop, a coarse stage over damping (the unbalance
rescaled to 1X), then bounded least squares in log10 of each, within 1/5 ... 5 times the
start and the simulator's own ranges (docs/fault_size.md, "Calibration"). Prints and writes
the misfit; a misfit above 1.5 is reported as NOT CALIBRATED (calibration_converged = false
in the file). Writes the machine file (TOML: [machine] the flat simulator parameters,
[channels] the --channel-map, [calibration] each value with its 68 % interval) for
`rotorcm analyze --machine FILE --fit`. The record must be displacement from DC-coupled
probes, named as the simulator's channels (disc_x, disc_y, journal_l_x, journal_l_y,
journal_r_x, journal_r_y) or mapped to them with --channel-map. Never replaces an existing
file. Takes 5-30 s on one core."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm calibrate``."""
    parser.add_argument("bag", metavar="HEALTHY_BAG", help="bag of the healthy machine")
    parser.add_argument("-o", "--out", required=True, metavar="MACHINE_TOML",
                        help="machine file to write (must not exist)")
    parser.add_argument("--preset", default=None,
                        help="starting preset (default: the bag's simulator parameters)")
    parser.add_argument("--rpm", type=float, default=None,
                        help="shaft speed (rev/min) when the bag has no keyphasor")
    parser.add_argument("--channel-map", default=None, metavar="BAG=SIM,...",
                        help="rename the bag's channels to the simulator's, e.g. "
                             "probe_x=disc_x,probe_y=disc_y (kept in the machine file's "
                             "[channels] table for analyze --fit --machine)")


def validate(args: argparse.Namespace) -> str | None:
    """Bag exists, output does not, preset known, rpm positive."""
    from pathlib import Path

    from rotorcm.apps.cli._bagcli import bag_not_found
    from rotorcm.bearings import available_presets

    missing = bag_not_found(args.bag)
    if missing:
        return missing
    if Path(args.out).exists():
        return f"{args.out} exists; calibrate never replaces a file: give another -o"
    if args.preset is not None and args.preset not in available_presets():
        return f"unknown preset {args.preset!r}: valid {', '.join(available_presets())}"
    if args.rpm is not None and not args.rpm > 0:
        return f"--rpm must be > 0, got {args.rpm}"
    if args.channel_map is not None:
        from rotorcm.apps.calibrate import parse_channel_map
        from rotorcm.errors import ParameterError

        try:
            args.channels = parse_channel_map(args.channel_map)
        except ParameterError as exc:
            return str(exc)
    return None


def run(args: argparse.Namespace) -> int:
    """Calibrate and write the machine file."""
    from fault_analyzer_node.offline import read_bag_records
    from rotor_sim_node.params import SimParams
    from rotorcm.apps.calibrate import calibrate_machine, fit_quality, write_machine_file
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.apps.cli._output import new_output
    from rotorcm.apps.fit import machine_from_custom_data
    from rotorcm.signals import Quantity

    with quiet_bag_warnings():
        records = read_bag_records(args.bag)
    rec = next((r for r in records if r.block.quantity is Quantity.DISPLACEMENT), None)
    if rec is None:
        print("ERROR: calibrate needs a displacement record; the bag has none",
              file=sys.stderr)
        return 1
    start, _ = (None, "") if args.preset else machine_from_custom_data(rec.custom_data)
    start = start or SimParams.from_preset(args.preset or "jis6306")
    if args.rpm is not None:
        shaft_hz = args.rpm / 60.0
    elif rec.shaft is not None and rec.shaft.shaft_speed_hz > 0:
        shaft_hz = rec.shaft.shaft_speed_hz
    else:
        print("ERROR: the bag has no shaft reference: give --rpm", file=sys.stderr)
        return 1
    cal = calibrate_machine(rec.block, shaft_hz, start, progress=lambda line: print(
        f"  {line}", file=sys.stderr), channel_map=getattr(args, "channels", None))
    with new_output(args.out) as out:
        write_machine_file(out, cal, source=f"rotorcm calibrate {args.bag} "
                                            f"at {60 * shaft_hz:.0f} rpm")
    print(f"wrote {args.out}: {fit_quality(cal.estimates)}, {cal.evaluations} simulator runs")
    print(cal.verdict())
    if not cal.converged:
        print(f"WARNING: {cal.verdict()}", file=sys.stderr)
    return 0
