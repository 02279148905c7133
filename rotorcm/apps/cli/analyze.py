"""``rotorcm analyze``: diagnose a bag offline (spectra, peaks, envelope, Poincare, faults)."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, replace
from typing import Any

from rotorcm.apps.analyzework import is_bag_directory

HELP = "diagnose a bag offline (spectra, peaks, envelope, Poincare, faults)"
DESCRIPTION = """Diagnose the vibration record of a bag.

Reads the longest contiguous run of every VibrationChunk topic (or of --topic alone) and
fuses them (displacement and velocity: line families; acceleration: envelope analysis of
localized defects), the shaft
reference (keyphasor instants; --rpm when there is none), and prints shaft speed, VC
frequency, motion type, fault hypotheses with evidence and the labelled peaks. --json prints
one object: shaft_hz, vc_hz, motion, faults[{type, confidence, severity, evidence}],
peaks[{freq_hz, amplitude, label}], bearing, sensor{status, problems[]}, notes[], and the
overall levels overall{CHANNEL: {velocity_rms_mm_s, displacement_pp_um, acceleration_rms_m_s2,
acceleration_peak_m_s2, crest_factor, kurtosis}} and iso20816{zone, machine_group, foundation,
velocity_rms_mm_s, channel, band_hz, limits_mm_s, source} (zone of the worst channel;
group 2, rigid foundation; docs/trend.md).

No fault verdict (faults empty, "diagnosis: none" with the reason; not "healthy") when the
sensor is at fault (NaN/Inf samples, a flat or dead channel, clipping, dropouts, sample-rate
changes: sensor.status "fault") or the record holds fewer than 50 shaft turns (docs/model.md §8
check 20); the reason is in notes[].

Bearing: --bearing NAME|FILE (a preset, a catalogue designation such as 6205, or a TOML file
with a [bearing] table; see `rotorcm bearing`), else the geometry or preset stored by
`rotorcm import` / `rotorcm simulate` in the bag's custom_data, else jis6306.

Outer-race waviness makes no new line (docs/model.md §4.2): give --baseline HEALTHY_BAG, a record of
the same machine when healthy at the same speed (within 1 %), analysed the same way; the
VC harmonics of every channel are compared with it.

--fit: the size of the two most confident hypotheses in the simulator's own parameter (e.g.
inner_waviness_pmax_m, outer_spall_depth_m, eccentricity_m) with a 90 % interval and the
normalised misfit, from the machine model a simulated bag carries (docs/classification.md,
"Fault size"); the faults are then ordered by confidence x fit_weight. A measured record has
no machine model: the fit is skipped, with the reason in notes[].

A directory of bags (DIR holding bags, not a bag itself): every bag is analysed (and, with
--fit, fitted) with the same options on the study engine's Dask cluster, one bag per task:
an embedded local cluster (--workers N, default one per core), an existing one (--scheduler
tcp://host:8786) or this process (--serial). --json prints one JSON object per line and bag
as they finish, {"bag": PATH, ...the keys above...} or {"bag": PATH, "error": "..."} for a
bag that could not be analysed (the others are still done); without --json one summary line
per bag. --out OUTDIR also writes OUTDIR/<bag name>.json per bag (an existing file only with
--force). Exit status 1 only when every bag failed.

examples:
  rotorcm analyze bags/run_7 --fit --json
  rotorcm analyze bags/ --fit --json --workers 2 > fits.jsonl
  rotorcm analyze bags/ --fit --scheduler tcp://host:8786 --out fits/"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm analyze``."""
    parser.add_argument("bag", metavar="BAG|DIR",
                        help="bag directory or .mcap file, or a directory of bags")
    parser.add_argument("--json", action="store_true", help="print the JSON contract only")
    parser.add_argument("--bearing", default=None, metavar="NAME|FILE",
                        help="bearing: preset (e.g. skf6205), catalogue designation (e.g. 6205; "
                             "rotorcm bearing list) or TOML file with a [bearing] table")
    parser.add_argument("--rpm", type=float, default=None,
                        help="shaft speed (rev/min) when the bag has no keyphasor")
    parser.add_argument("--channel", default=None, help="channel for the fault rules")
    parser.add_argument("--journal-channels", default="", metavar="X,Y[,X,Y]",
                        help="DC-coupled journal displacement channels measured from the "
                             "housing centre (e.g. journal_l_x,journal_l_y of a simulated bag): "
                             "excessive clearance from the journal excursion vs the nominal gap")
    parser.add_argument("--topic", default=None,
                        help="analyse this vibration topic alone (default: all, fused)")
    parser.add_argument("--window-s", type=float, default=None,
                        help="Welch segment length (s); default 75 shaft turns (bin 0.013 f_s, "
                             "enough to part VC from 3X, docs/model.md §8 check 20), at least "
                             "1 s, at most half the record")
    parser.add_argument("--peaks", type=int, default=12, help="peaks to print (default 12)")
    parser.add_argument("--baseline", default=None, metavar="HEALTHY_BAG",
                        help="bag of the same machine when healthy at the same speed: VC "
                             "harmonics are compared with it (outer-race waviness)")
    parser.add_argument("--machine", default=None, metavar="MACHINE_TOML",
                        help="machine file of `rotorcm calibrate` for --fit (default: the "
                             "bag's own simulator parameters)")
    parser.add_argument("--fit", action="store_true",
                        help="estimate the size of the top hypotheses in physical units by "
                             "fitting the machine's simulator to the measured line levels "
                             "(simulated bags; a few seconds per hypothesis); adds size, "
                             "misfit and fit_weight to each fitted fault")
    parser.add_argument("--scores", action="store_true",
                        help="report the rules' scores as confidences instead of the "
                             "calibrated confidences (docs/classification.md, \"Score and "
                             "confidence\")")
    batch = parser.add_argument_group("a directory of bags (on the Dask engine)")
    batch.add_argument("--serial", action="store_true",
                       help="analyse the bags in this process (no Dask)")
    batch.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of the local Dask cluster (default: one per core)")
    batch.add_argument("--scheduler", default=None, metavar="ADDR",
                       help="existing Dask scheduler (tcp://host:8786)")
    batch.add_argument("--out", default=None, metavar="OUTDIR",
                       help="also write OUTDIR/<bag name>.json per bag")
    batch.add_argument("--force", action="store_true",
                       help="overwrite existing OUTDIR/<bag name>.json files")
    batch.add_argument("--no-progress", action="store_true", help="no progress bar")


def validate(args: argparse.Namespace) -> str | None:
    """Bag must exist; numbers positive; preset known."""
    from rotorcm.apps.cli._bagcli import bag_not_found
    from rotorcm.bearing_catalog import resolve_bearing
    from rotorcm.errors import RotorcmError

    missing = bag_not_found(args.bag) or bag_not_found(args.baseline, "baseline bag")
    if missing:
        return missing
    if args.machine is not None:
        from rotorcm.apps.calibrate import read_machine_file
        from rotorcm.errors import ParameterError

        if not args.fit:
            return "--machine is the machine model of --fit: give --fit too"
        try:
            args.machine_params = read_machine_file(args.machine)
            args.machine_channels, args.machine_verdict = _machine_extras(args.machine)
        except ParameterError as exc:
            return str(exc)
    if args.rpm is not None and not args.rpm > 0:
        return f"--rpm must be > 0, got {args.rpm}"
    if args.window_s is not None and not args.window_s > 0:
        return f"--window-s must be > 0, got {args.window_s}"
    if args.peaks < 0:
        return f"--peaks must be >= 0, got {args.peaks}"
    if args.bearing is not None:
        try:
            resolve_bearing(args.bearing)
        except RotorcmError as exc:
            return str(exc)
    return _validate_directory(args)


def _validate_directory(args: argparse.Namespace) -> str | None:
    """Options of a directory of bags: executor choice, outputs never overwritten without
    --force; refused for a single bag."""
    from pathlib import Path

    from rotorcm.apps.analyzework import output_file
    from rotorcm.apps.trendwork import bag_files

    given = [o for o, v in (("--serial", args.serial), ("--workers", args.workers),
                            ("--scheduler", args.scheduler), ("--out", args.out),
                            ("--force", args.force)) if v]
    if not is_bag_directory(args.bag):
        return (f"{', '.join(given)} take(s) a directory of bags; {args.bag} is one bag"
                if given else None)
    from rotorcm.apps.cli._engine import engine_option_error

    conflict = engine_option_error(serial=args.serial, workers=args.workers,
                                   scheduler=args.scheduler)
    if conflict:
        return conflict
    bags = bag_files(args.bag)
    if not bags:
        return (f"no bags in {args.bag} (bag directories with metadata.yaml or an .mcap "
                "file, or .mcap files, directly under it)")
    if args.out is not None:
        if Path(args.out).exists() and not Path(args.out).is_dir():
            return f"output {args.out} exists and is not a directory"
        there = [f for f in (output_file(args.out, b) for b in bags) if f.exists()]
        if there and not args.force:
            return (f"output {there[0]} already exists ({len(there)} of {len(bags)} "
                    "files; give --force to overwrite them)")
    return None


def _machine_extras(path: str) -> tuple[dict[str, str], str]:
    """The channel map of a machine file and, when its calibration did not converge, the
    verdict to note (``""`` otherwise)."""
    from rotorcm.apps.calibrate import machine_file_verdict, read_machine_channels

    converged, verdict = machine_file_verdict(path)
    return read_machine_channels(path), "" if converged else verdict


def _fit_blocks(args: argparse.Namespace, blocks: list[Any]) -> list[Any]:
    """The records as the fit sees them: channels renamed by the machine file's
    ``[channels]`` map (issue 16: a measured machine's probe names → the simulator's)."""
    mapping = getattr(args, "machine_channels", None)
    if not mapping:
        return blocks
    from rotorcm.apps.calibrate import apply_channel_map

    return [apply_channel_map(b, mapping, strict=False) for b in blocks]


def _require_speed(args: argparse.Namespace, shaft) -> None:
    """A bag without a shaft reference needs --rpm (one-line SignalError otherwise)."""
    if shaft is None and args.rpm is None:
        from rotorcm.errors import SignalError

        msg = (f"{args.bag} has no shaft reference (no keyphasor, no speed): pass --rpm "
               "(e.g. a bag from rotorcm import without --rpm)")
        raise SignalError(msg)


def _baseline(args: argparse.Namespace, bearing, cfg, shaft_hz: float | None,
              topics: list[str]) -> list:
    """One VcBaseline per analysed topic that the --baseline bag also holds (the first,
    the main record's, must be there), analysed like the record (bearing, config); a
    warning when the baseline itself is not healthy.

    Raises
    ------
    BagError, SignalError, ParameterError
        As :func:`~fault_analyzer_node.offline.baseline_from_bag` for the main topic.
    """
    from fault_analyzer_node.offline import baseline_from_bag
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.bag.reader import BagReader

    with quiet_bag_warnings():
        with BagReader(args.baseline) as r:
            present = set(r.topics)
        out = []
        for k, topic in enumerate(topics):
            if k and topic not in present:
                continue
            base, d = baseline_from_bag(args.baseline, bearing=bearing, config=cfg,
                                        topic=topic, channel=args.channel, shaft_hz=shaft_hz)
            out.append(base)
            if k == 0 and not d.healthy:
                top = d.faults[0] if d.faults else None
                what = f"{top.type.value} {top.confidence:.2f}" if top else d.no_verdict
                print(f"WARNING: baseline {args.baseline} is not healthy ({what}); it is used "
                      "as the reference all the same", file=sys.stderr)
    return out


@dataclass
class BagDiagnosis:
    """What :func:`diagnose` found in one bag (the CLI prints it)."""

    records: list[Any]
    diagnosis: Any
    notes: list[str]
    fits: list[Any]
    config: Any
    bearing_name: str
    bearing_source: str

    def as_json(self, *, fit: bool) -> dict[str, object]:
        """The ``--json`` contract (with the ``--fit`` fields when ``fit``)."""
        out = self.diagnosis.as_json(self.notes)
        if fit:
            _add_fits(out, self.diagnosis, self.fits)
        return out


def diagnose(args: argparse.Namespace) -> BagDiagnosis:
    """Read, analyse and (``--fit``) size the faults of the bag ``args.bag``.

    Raises
    ------
    RotorcmError
        Unreadable bag, no speed, bad baseline (one-line errors of the CLI).
    """
    from fault_analyzer_node._input import channel_list
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.offline import (
        default_segment_s,
        read_bag_record,
        read_bag_records,
        rotor_from_custom_data,
    )
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.bag.keys import MODEL_KEY

    with quiet_bag_warnings():
        records = ([read_bag_record(args.bag, topic=args.topic)] if args.topic
                   else read_bag_records(args.bag))
    rec = records[0]
    _require_speed(args, rec.shaft)
    from rotorcm.bearing_catalog import bearing_of_record

    bearing, name, source = bearing_of_record(args.bearing, rec.custom_data)
    shaft_hz = args.rpm / 60.0 if args.rpm is not None else None
    segment_s = args.window_s or default_segment_s(rec.block.duration_s, rec.shaft, shaft_hz)
    cfg = AnalyzerConfig(window_s=min(segment_s, rec.block.duration_s),
                         fluid_film=rec.custom_data.get(MODEL_KEY) == "gas_journal",
                         journal_channels=channel_list(args.journal_channels),
                         rotor=rotor_from_custom_data(rec.custom_data))
    if getattr(args, "scores", False):  # the documented opt-out of the calibrated confidence
        cfg = replace(cfg, calibration=None)
    baseline = (_baseline(args, bearing, cfg, shaft_hz, [r.topic for r in records])
                if args.baseline else None)
    blocks = [r.block for r in records]
    stream = sum((r.sensor for r in records[1:]), records[0].sensor)
    d = analyze(blocks if len(blocks) > 1 else blocks[0], bearing=bearing, shaft=rec.shaft,
                shaft_hz=shaft_hz, config=cfg, channel=args.channel, baseline=baseline,
                stream_health=stream)
    notes = [*(n for r in records for n in r.notes), *d.notes]
    fits: list[Any] = []  # FitOutcome of rotorcm.apps.fit (imported only with --fit)
    if args.fit and d.has_verdict:
        from rotorcm.apps.fit import fit_diagnosis, ranked

        fits, fit_notes = fit_diagnosis(d, _fit_blocks(args, blocks), rec.custom_data,
                                        machine=getattr(args, "machine_params", None))
        notes += fit_notes
        if getattr(args, "machine_verdict", ""):
            notes.append(f"machine file {args.machine}: {args.machine_verdict}")
        d.faults[:] = ranked(d.faults, fits)
    return BagDiagnosis(records, d, notes, fits, cfg, name, source)


def run(args: argparse.Namespace) -> int:
    """Analyze and print (text or JSON); a directory of bags on the study engine."""
    if is_bag_directory(args.bag):
        return _run_directory(args)
    res = diagnose(args)
    records, d, notes, fits, cfg = res.records, res.diagnosis, res.notes, res.fits, res.config
    rec, name, source = records[0], res.bearing_name, res.bearing_source
    for note in notes:
        print(f"WARNING: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps(res.as_json(fit=args.fit), indent=2))
        return 0
    b = rec.block
    print(f"bag {args.bag}: topic {', '.join(r.topic for r in records)}, channel {d.channel} "
          f"of {', '.join(b.channel_names)}; "
          f"{', '.join(f'{r.block.quantity.name.lower()} in {r.block.unit}' for r in records)}, "
          f"{b.sample_rate_hz:g} Hz, {b.duration_s:.2f} s")
    if cfg.fluid_film:
        print(f"shaft {d.shaft_hz:.3f} Hz ({60 * d.shaft_hz:.0f} rpm)   fluid-film bearing "
              "(gas_journal model): shaft lines and whirl only")
    else:
        print(f"shaft {d.shaft_hz:.3f} Hz ({60 * d.shaft_hz:.0f} rpm)   VC (=BPFO) "
              f"{d.vc_hz:.3f} Hz   bearing {name} ({source})")
    print(f"motion: {d.motion.label}")
    print(f"sensor: {d.sensor.status}")
    for problem in d.sensor.problems:
        print(f"  - {problem}")
    if d.confidence_basis:
        print(f"confidence: {d.confidence_basis}")
    if not d.has_verdict:
        print(f"diagnosis: none ({d.no_verdict})")
    elif d.healthy:
        print("diagnosis: healthy (no fault hypothesis above the report confidence)")
    else:
        print("diagnosis (most likely first):")
        for i, h in enumerate(d.faults, 1):
            order = f", wave order {h.wave_order}" if h.wave_order else ""
            print(f"  {i}. {h.type.value}  confidence {h.confidence:.2f}  severity "
                  f"{h.severity:.2f}{order}")
            print(f"     evidence: {h.evidence}")
            for o in (o for o in fits if o.hypothesis is h):
                at = (f" at wave order {o.order} (not {h.wave_order})"
                      if o.order is not None and o.order != h.wave_order else "")
                print(f"     estimated {o.size.text()}{at}, misfit {o.size.misfit:.2f}"
                      if o.size else f"     size not fitted: {o.reason}")
            if args.fit and h.type.value == "unbalance":
                _print_grade(d, fits)
    print(f"strongest peaks (of {len(d.peaks)}):")
    for p in sorted(d.peaks, key=lambda q: -float(q["snr"]))[: args.peaks]:
        print(f"  {float(p['freq_hz']):10.3f} Hz  {p['spectrum']:9s} "
              f"amp {float(p['amplitude']):.4g}  SNR {float(p['snr']):6.1f}  {p['label'] or '-'}")
    for note in notes:
        print(f"note: {note}")
    return 0


def _run_directory(args: argparse.Namespace) -> int:
    """Every bag of ``args.bag`` on the study engine: one JSON line (``--json``) or summary
    line per bag as it finishes, failures reported and the others still done."""
    import math
    from pathlib import Path

    from rotorcm.apps.analyzework import AnalyzeJob, evaluate_job, output_file
    from rotorcm.apps.cli._output import OutputError
    from rotorcm.apps.study.engine import ExecutorOptions, make_progress, run_groups
    from rotorcm.apps.trendwork import bag_files

    bags = bag_files(args.bag)
    options = {k: v for k, v in vars(args).items() if not k.startswith("_")}
    jobs = [AnalyzeJob(bag=b, options=options) for b in bags]
    if args.out is not None:
        try:
            Path(args.out).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            msg = f"cannot create output directory {args.out}: {exc.strerror or exc}"
            raise OutputError(msg) from None
    failed: list[str] = []
    bar = make_progress(len(jobs), disable=args.no_progress, desc="bags")

    def on_group(gid: int, results: list) -> None:
        (res,) = results
        bar.update(1)
        line = json.dumps(res.as_json())
        if args.out is not None:
            output_file(args.out, res.bag).write_text(line + "\n", encoding="utf-8")
        if res.error:
            failed.append(res.bag)
            print(f"WARNING: {res.bag} not analysed: {res.error}", file=sys.stderr)
        print(line if args.json else f"{res.bag}: {res.summary or 'FAILED: ' + res.error}",
              flush=True)

    serial = args.serial or (len(jobs) == 1 and not args.scheduler and not args.workers)
    opts = ExecutorOptions(serial=serial, scheduler=args.scheduler, workers=args.workers)
    try:
        stats = run_groups([[j] for j in jobs], evaluate_job, options=opts, on_group=on_group,
                           key_prefix="rotorcm-analyze")
    finally:
        bar.close()
    rate = 60.0 * len(jobs) / stats.elapsed_s if stats.elapsed_s > 0 else math.nan
    out = f"; one file per bag in {args.out}" if args.out is not None else ""
    print(f"analysed {len(jobs) - len(failed)} of {len(jobs)} bag(s) in {args.bag} "
          f"({len(failed)} failed; {stats.executor}, {stats.workers} worker(s), "
          f"{rate:.1f} bags/min{out})", file=sys.stderr)
    return 1 if len(failed) == len(jobs) else 0


def _unbalance_fit(fits):
    return next((o for o in fits if o.hypothesis.type.value == "unbalance"), None)


def _add_fits(out: dict[str, object], d, fits) -> None:
    """Additive ``--fit`` fields of every fitted fault (matched by position after ranking)."""
    from rotorcm.apps.fit import add_fit_fields

    faults = out["faults"]
    assert isinstance(faults, list)
    add_fit_fields(faults, d, fits)


def _print_grade(d, fits) -> None:
    from rotorcm.apps.fit import balance_quality

    g = balance_quality(_unbalance_fit(fits), d)
    if g is not None:
        print(f"     balance quality (ISO 21940-11) at {60 * d.shaft_hz:.0f} rpm: "
              f"e·Ω = {g['g_mm_s']:.3g} mm/s, meets {g['grade']} ({g['source']})")
