"""``rotorcm bearing``: show a bearing's geometry and defect frequencies, list the catalogue."""

from __future__ import annotations

import argparse
import json
import math

HELP = "show a bearing's geometry and defect frequencies; list the bearing catalogue"
DESCRIPTION = """Bearings: presets, the deep-groove catalogue, or a TOML file of your own.

  rotorcm bearing show NAME|FILE [--rpm RPM] [--json]
      geometry (balls, ball and pitch diameters, contact angle, contact diameters; for a
      catalogue bearing also bore, outside diameter and width with the source of each value)
      and the defect frequencies per Hz of shaft speed (orders FTF, BPFO, BPFI, BSF), with
      the source of the formulas; --rpm adds the frequencies in Hz at that speed.
  rotorcm bearing list [--json]
      the presets and the catalogue (6200-6210, 6300-6310).

NAME is a preset (jis6306, skf6205) or a catalogue designation (6205); FILE is a TOML file
with a [bearing] table: n_balls and inner_race_contact_diameter_m + outer_race_contact_diameter_m,
or ball_diameter_m + pitch_diameter_m (m), optionally contact_angle_rad. The same NAME|FILE
is accepted by `--bearing` of analyze, import and report, and by the analyzer node's
`bearing` parameter.

example: rotorcm bearing show 6306 --rpm 1200"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm bearing show|list``."""
    sub = parser.add_subparsers(dest="bearing_command", metavar="{show,list}")
    show = sub.add_parser("show", help="geometry and defect frequencies of one bearing")
    show.add_argument("bearing", metavar="NAME|FILE",
                      help="preset, catalogue designation or TOML file")
    show.add_argument("--rpm", type=float, default=None,
                      help="also print the frequencies (Hz) at this shaft speed (rev/min)")
    show.add_argument("--json", action="store_true", help="print one JSON object")
    lst = sub.add_parser("list", help="the presets and the deep-groove catalogue")
    lst.add_argument("--json", action="store_true", help="print one JSON object")


def validate(args: argparse.Namespace) -> str | None:
    """A sub-command is given; the speed is positive."""
    if args.bearing_command is None:
        return "give a sub-command: rotorcm bearing show NAME|FILE, or rotorcm bearing list"
    rpm = getattr(args, "rpm", None)
    if rpm is not None and not (math.isfinite(rpm) and rpm > 0):
        return f"--rpm must be > 0, got {rpm}"
    return None


def _show(args: argparse.Namespace) -> int:
    from rotorcm.bearing_catalog import FORMULA_SOURCE, bearing_orders, resolve_bearing

    res = resolve_bearing(args.bearing)
    g = res.geometry
    orders = bearing_orders(g)
    geometry = {
        "n_balls": g.n_balls,
        "ball_diameter_m": g.ball_diameter_m,
        "pitch_diameter_m": g.pitch_diameter_m,
        "contact_angle_rad": g.contact_angle_rad,
        "inner_race_contact_diameter_m": g.inner_race_contact_diameter_m,
        "outer_race_contact_diameter_m": g.outer_race_contact_diameter_m,
    }
    out: dict[str, object] = {"name": g.name, "kind": res.kind, "source": res.source,
                              "description": g.description, "geometry": geometry,
                              "orders": orders, "formulas": FORMULA_SOURCE}
    e = res.entry
    if e is not None:
        out["boundary"] = {"bore_m": e.bore_m, "outside_diameter_m": e.outside_diameter_m,
                           "width_m": e.width_m}
        out["sources"] = {"dimensions": e.dimensions_source, "balls": e.balls_source,
                          "pitch": e.pitch_source}
    if args.rpm is not None:
        out["shaft_rpm"] = args.rpm
        out["frequencies_hz"] = {k: v * args.rpm / 60.0 for k, v in orders.items()}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"bearing {g.name} ({'rotorcm catalogue' if e else f'{res.kind} {res.source}'})")
    if g.description:
        print(f"  {g.description}")
    if e is not None:
        print(f"  bore {e.bore_m * 1e3:g} mm, outside diameter {e.outside_diameter_m * 1e3:g} mm,"
              f" width {e.width_m * 1e3:g} mm    source: {e.dimensions_source}")
        print(f"  balls source: {e.balls_source}")
        print(f"  pitch source: {e.pitch_source}")
    print(f"  {g.n_balls} balls, ball diameter {g.ball_diameter_m * 1e3:.3f} mm, pitch diameter "
          f"{g.pitch_diameter_m * 1e3:.3f} mm, contact angle "
          f"{math.degrees(g.contact_angle_rad):g} deg")
    print(f"  race contact diameters: inner {g.inner_race_contact_diameter_m * 1e3:.3f} mm, outer "
          f"{g.outer_race_contact_diameter_m * 1e3:.3f} mm")
    speed = f"   at {args.rpm:g} rpm" if args.rpm is not None else ""
    print(f"defect frequencies per Hz of shaft speed (orders){speed}:")
    for k, v in orders.items():
        hz = f"   {v * args.rpm / 60.0:10.3f} Hz" if args.rpm is not None else ""
        print(f"  {k:5s} {v:8.4f}{hz}")
    print(f"formulas: {FORMULA_SOURCE}")
    return 0


def _list(args: argparse.Namespace) -> int:
    from rotorcm.bearing_catalog import bearing_orders, catalogue
    from rotorcm.bearings import available_presets, load_preset

    presets = {n: bearing_orders(load_preset(n)) for n in available_presets()}
    rows = catalogue()
    if args.json:
        print(json.dumps({"presets": [{"name": n, "orders": o} for n, o in presets.items()],
                          "catalogue": [{**e.as_dict(), "orders": bearing_orders(e.geometry())}
                                        for e in rows]}, indent=2))
        return 0
    print("presets (rotorcm/presets):")
    for n, o in presets.items():
        print(f"  {n:8s} BPFO {o['BPFO']:.4f}  BPFI {o['BPFI']:.4f}  BSF {o['BSF']:.4f}  "
              f"FTF {o['FTF']:.4f}")
    print("catalogue (rotorcm/data/deep_groove_ball_bearings.csv; orders per Hz of shaft speed):")
    print(f"  {'name':6s} {'d mm':>5s} {'D mm':>5s} {'B mm':>5s} {'Nb':>3s} {'Db mm':>7s} "
          f"{'Dp mm':>7s}   BPFO    BPFI    BSF     FTF    ball source")
    for e in rows:
        o = bearing_orders(e.geometry())
        print(f"  {e.designation:6s} {e.bore_m * 1e3:5g} {e.outside_diameter_m * 1e3:5g} "
              f"{e.width_m * 1e3:5g} {e.n_balls:3d} {e.ball_diameter_m * 1e3:7.3f} "
              f"{e.pitch_diameter_m * 1e3:7.3f} {o['BPFO']:7.4f} {o['BPFI']:7.4f} "
              f"{o['BSF']:7.4f} {o['FTF']:7.4f} {e.balls_source.split(']')[0]}]")
    print("  [A] = assumption (ball complement recalled, check your maker's data); "
          "`rotorcm bearing show NAME` prints every source")
    return 0


def run(args: argparse.Namespace) -> int:
    """Dispatch ``show`` / ``list``."""
    return _show(args) if args.bearing_command == "show" else _list(args)
