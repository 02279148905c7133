"""``rotorcm trend``: a machine's history of overall levels, zones, faults and alarms."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

HELP = "machine history: add bags to the trend store, show it with alarms, export Parquet"
DESCRIPTION = """Trend store of analysed windows (SQLite; default file under the user's data
directory, --db FILE to choose one; an existing file that is not a trend store is refused
and left untouched).

  rotorcm trend add BAG... --machine ID       analyse bags, one row per window
  rotorcm trend add DIR/ --machine ID [--workers 2 | --scheduler tcp://host:8786]
                                              a directory of bags on Dask (resume: bags
                                              already in the store are skipped)
  rotorcm trend show --machine ID [--json] [--plot FILE]
  rotorcm trend export --machine ID -o FILE.parquet

Alarms (show, report): velocity RMS in the ISO band against the ISO 20816 zones (alert on
entering zone C, danger on entering zone D, for --machine-group/--foundation), the
machine's own baseline (mean + 3 sigma of its first 10 healthy windows; danger +6 dB) and
--rate-alert (mm/s per day); displacement p-p against the ISO relative-shaft-vibration
zones at the row's speed and its own baseline; acceleration RMS against its own baseline;
with --persistence windows and --hysteresis. The row's alarm is the worst."""


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--machine", required=True, help="machine id")
    p.add_argument("--db", default=None, help="trend store file (default: "
                   "<user data dir>/rotorcm/trend.sqlite)")


def add_alarm_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the alarm limits (``trend show``, ``report --trend-db``)."""
    p.add_argument("--machine-group", default="group2", choices=["group1", "group2"],
                   help="ISO 20816-3 machine group (group1 > 300 kW, group2 15-300 kW)")
    p.add_argument("--foundation", default="rigid", choices=["rigid", "flexible"])
    p.add_argument("--baseline-windows", type=int, default=10,
                   help="healthy windows of the learned baseline (>= 10; 0 = none)")
    p.add_argument("--rate-alert", type=float, default=None, metavar="MM_S_PER_DAY",
                   help="alert when velocity RMS rises faster (mm/s per day)")
    p.add_argument("--persistence", type=int, default=2,
                   help="consecutive windows that raise or clear an alarm (default 2)")
    p.add_argument("--hysteresis", type=float, default=0.1,
                   help="an alarm clears below (1 - hysteresis) x its limit (default 0.1)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Subcommands add, show, export."""
    sub = parser.add_subparsers(dest="trend_command", metavar="ACTION", required=True)
    add = sub.add_parser("add", help="analyse bags and append one row per window")
    add.add_argument("bags", nargs="+", metavar="BAG", help="bags, or directories of bags")
    _common(add)
    add.add_argument("--bearing", default=None,
                     help="bearing preset, catalogue designation or TOML file (default: the "
                          "bag's)")
    add.add_argument("--rpm", type=float, default=None, help="shaft speed without keyphasor")
    add.add_argument("--window-s", type=float, default=None,
                     help="window length (s); default: the whole record is one window")
    add.add_argument("--machine-group", default="group2", choices=["group1", "group2"])
    add.add_argument("--foundation", default="rigid", choices=["rigid", "flexible"])
    add.add_argument("--serial", action="store_true", help="analyse in this process (no Dask)")
    add.add_argument("--workers", type=int, default=None,
                     help="local Dask workers (default: one per core)")
    add.add_argument("--scheduler", default=None, metavar="ADDR",
                     help="existing Dask scheduler (tcp://host:8786)")
    add.add_argument("--no-progress", action="store_true", help="no progress bar")
    show = sub.add_parser("show", help="print the history with the alarm state")
    _common(show)
    show.add_argument("--json", action="store_true", help="one JSON object per row")
    show.add_argument("--plot", default=None, metavar="FILE",
                      help="plot levels against time (zones, alarm limits) to FILE (.png/.svg)")
    show.add_argument("--force", action="store_true", help="overwrite an existing --plot FILE")
    add_alarm_arguments(show)
    exp = sub.add_parser("export", help="write the machine's rows as Parquet")
    _common(exp)
    exp.add_argument("-o", "--out", required=True, help="Parquet file to write")
    exp.add_argument("--force", action="store_true", help="overwrite an existing file")


def validate(args: argparse.Namespace) -> str | None:
    """Paths exist, numbers sane, outputs never overwritten without --force."""
    if not args.machine.strip():
        return "--machine must not be empty"
    if args.trend_command == "add":
        from rotorcm.apps.cli._engine import engine_option_error
        from rotorcm.bearing_catalog import resolve_bearing
        from rotorcm.errors import RotorcmError

        missing = [b for b in args.bags if not Path(b).exists()]
        if missing:
            return f"bag not found: {missing[0]}"
        if args.rpm is not None and not args.rpm > 0:
            return f"--rpm must be > 0, got {args.rpm}"
        if args.window_s is not None and not args.window_s > 0:
            return f"--window-s must be > 0, got {args.window_s}"
        engine_error = engine_option_error(serial=args.serial, workers=args.workers,
                                           scheduler=args.scheduler)
        if engine_error:
            return engine_error
        if args.bearing is not None:
            try:  # a preset, a catalogue designation or a TOML file, as rotorcm analyze
                resolve_bearing(args.bearing)
            except RotorcmError as exc:
                return str(exc)
    else:
        db = _db(args)
        if not db.is_file():
            return f"trend store not found: {db}"
        out = args.out if args.trend_command == "export" else args.plot
        if out is not None and Path(out).exists() and not args.force:
            return f"output {out} already exists (give --force to overwrite it)"
    return None


def _db(args: argparse.Namespace) -> Path:
    from rotorcm.trend.store import default_db_path

    return Path(args.db) if args.db else default_db_path()


def alarm_configs(args: argparse.Namespace) -> dict:
    """AlarmConfig per trended quantity of the alarm options: velocity RMS against the ISO
    zones, its baseline and --rate-alert; displacement p-p and acceleration RMS against
    their baselines."""
    from dataclasses import replace

    from rotorcm.iso20816 import zone_limits
    from rotorcm.trend.alarms import default_alarm_set

    out = default_alarm_set(zone_limits(args.machine_group, args.foundation),
                            baseline_windows=args.baseline_windows,
                            persistence=args.persistence, hysteresis=args.hysteresis)
    out["velocity_rms_mm_s"] = replace(out["velocity_rms_mm_s"],
                                       rate_alert_per_day=args.rate_alert)
    return out


def history_alarms(rows, configs) -> list:
    """Per row: the worst alarm state over the quantities and ``{quantity: state}`` (only
    healthy rows teach the baselines)."""
    from rotorcm.trend.alarms import QUANTITIES, evaluate_rows

    states = evaluate_rows([r.time_ns * 1e-9 for r in rows],
                           [{k: getattr(r, k) for k in QUANTITIES} for r in rows], configs,
                           healthy=[r.healthy for r in rows],
                           shaft_hz=[r.shaft_hz for r in rows])
    return [(max(st.values(), key=lambda s: s.level) if st else None, st) for st in states]


def velocity_alarms(rows, configs) -> list:
    """The velocity-RMS alarm state of every row (a row without a level keeps the last)."""
    from rotorcm.trend.alarms import evaluate

    return evaluate([r.time_ns * 1e-9 for r in rows], [r.velocity_rms_mm_s for r in rows],
                    configs["velocity_rms_mm_s"], healthy=[r.healthy for r in rows])


def _jobs(args: argparse.Namespace) -> list:
    from rotorcm.apps.trendwork import TrendJob, bag_files

    bags: list[str] = []
    for b in args.bags:
        p = Path(b)
        is_bag = p.is_file() or (p / "metadata.yaml").is_file() or any(p.glob("*.mcap"))
        bags.extend([b] if is_bag else bag_files(p))
    return [TrendJob(bag=b, machine=args.machine, bearing=args.bearing, rpm=args.rpm,
                     window_s=args.window_s, machine_group=args.machine_group,
                     foundation=args.foundation) for b in dict.fromkeys(bags)]


def _add(args: argparse.Namespace) -> int:
    from rotorcm.apps.study.engine import ExecutorOptions, make_progress, run_groups
    from rotorcm.apps.trendwork import bag_source, evaluate_job
    from rotorcm.trend.store import TrendStore

    jobs = _jobs(args)
    with TrendStore(_db(args)) as store:
        known = store.sources(args.machine)
        todo = [j for j in jobs if bag_source(j.bag) not in known]
        skipped = len(jobs) - len(todo)
        if skipped:
            print(f"resume: {skipped} bag(s) already in {store.path} for {args.machine}, "
                  "skipped", file=sys.stderr)
        if not todo:
            print(f"nothing to add ({len(jobs)} bag(s) already in {store.path})")
            return 0
        added, failed = [0], [0]
        bar = make_progress(len(todo), disable=args.no_progress, desc="bags")

        def on_group(gid: int, results: list) -> None:
            (out,) = results
            bar.update(1)
            if out.error:
                failed[0] += 1
                print(f"\nWARNING: skipped {out.bag}: {out.error}", file=sys.stderr)
                return
            added[0] += store.add(out.rows)  # one transaction per bag

        serial = args.serial or (len(todo) == 1 and not args.scheduler and not args.workers)
        opts = ExecutorOptions(serial=serial, scheduler=args.scheduler, workers=args.workers)
        try:
            stats = run_groups([[j] for j in todo], evaluate_job, options=opts,
                               on_group=on_group, key_prefix="rotorcm-trend")
        finally:
            bar.close()
    rate = 60.0 * len(todo) / stats.elapsed_s if stats.elapsed_s > 0 else math.nan
    print(f"added {added[0]} row(s) from {len(todo) - failed[0]} bag(s) to {_db(args)} "
          f"(machine {args.machine}; {failed[0]} skipped; {stats.executor}, "
          f"{stats.workers} worker(s), {rate:.1f} bags/min)")
    return 1 if failed[0] and failed[0] == len(todo) else 0


def _rows(args: argparse.Namespace) -> list:
    from rotorcm.errors import RotorcmError
    from rotorcm.trend.store import TrendStore

    with TrendStore(_db(args)) as store:
        rows = store.rows(args.machine)
        if not rows:
            known = ", ".join(store.machines()) or "none"
            msg = f"no rows of machine {args.machine!r} in {store.path} (machines: {known})"
            raise RotorcmError(msg)
    return rows


def _show(args: argparse.Namespace) -> int:
    from datetime import UTC, datetime

    rows = _rows(args)
    configs = alarm_configs(args)
    for r, (s, per) in zip(rows, history_alarms(rows, configs), strict=True):
        level = s.level.name.lower() if s else "normal"
        message = s.message if s else "no level"
        if args.json:
            print(json.dumps({**r.as_dict(), "alarm": level, "alarm_explanation": message,
                              "alarms": {k: {"level": a.level.name.lower(),
                                             "explanation": a.message}
                                         for k, a in per.items()}}))
            continue
        when = datetime.fromtimestamp(r.time_ns * 1e-9, UTC).strftime("%Y-%m-%d %H:%M:%S")
        fault = f"{r.top_fault} {r.top_confidence:.2f}" if r.top_fault else (
            "no verdict" if r.no_verdict else "healthy")
        pp = ("      -" if math.isnan(r.displacement_pp_um)
              else f"{r.displacement_pp_um:7.2f}")
        print(f"{when}  {60 * r.shaft_hz:7.0f} rpm  v {r.velocity_rms_mm_s:7.3f} mm/s  "
              f"zone {r.zone or '-'}  pp {pp} um  {fault:28s}  "
              f"{level:6s} {message}")
    if args.plot:
        from rotorcm.apps.report.trendfig import trend_figure
        from rotorcm.iso20816 import zone_limits

        trend_figure(rows, velocity_alarms(rows, configs), configs["velocity_rms_mm_s"],
                     args.plot,
                     limits=zone_limits(args.machine_group, args.foundation))
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def _export(args: argparse.Namespace) -> int:
    import pyarrow.parquet as pq

    from rotorcm.trend.store import rows_table

    rows = _rows(args)
    out = Path(args.out)
    tmp = out.with_name(f".{out.name}.tmp")
    pq.write_table(rows_table(rows), tmp)
    tmp.replace(out)
    print(f"wrote {out}: {len(rows)} rows of machine {args.machine}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Dispatch to add, show or export."""
    return {"add": _add, "show": _show, "export": _export}[args.trend_command](args)
