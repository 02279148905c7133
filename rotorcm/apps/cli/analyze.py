"""``rotorcm analyze``: diagnose a bag offline (spectra, peaks, envelope, Poincare, faults)."""

from __future__ import annotations

import argparse
import json
import sys

HELP = "diagnose a bag offline (spectra, peaks, envelope, Poincare, faults)"
DESCRIPTION = """Diagnose the vibration record of a bag.

Reads the longest contiguous run of every VibrationChunk topic (or of --topic alone) and
fuses them (displacement and velocity: line families; acceleration: envelope analysis of
localized defects), the shaft
reference (keyphasor instants; --rpm when there is none), and prints shaft speed, VC
frequency, motion type, fault hypotheses with evidence and the labelled peaks. --json prints
one object: shaft_hz, vc_hz, motion, faults[{type, confidence, severity, evidence}],
peaks[{freq_hz, amplitude, label}], bearing, sensor{status, problems[]}, notes[].

No fault verdict (faults empty, "diagnosis: none" with the reason; not "healthy") when the
sensor is at fault (NaN/Inf samples, a flat or dead channel, clipping, dropouts, sample-rate
changes: sensor.status "fault") or the record holds fewer than 50 shaft turns (docs/model.md §8
check 20); the reason is in notes[].

Bearing: --bearing PRESET, else the preset stored by `rotorcm import` / `rotorcm simulate`
in the bag's custom_data, else jis6306.

Outer-race waviness makes no new line (docs/model.md §4.2): give --baseline HEALTHY_BAG, a record of
the same machine when healthy at the same speed (within 1 %), analysed the same way; the
VC harmonics of every channel are compared with it."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm analyze``."""
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")
    parser.add_argument("--json", action="store_true", help="print the JSON contract only")
    parser.add_argument("--bearing", default=None, help="bearing preset (e.g. skf6205)")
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


def validate(args: argparse.Namespace) -> str | None:
    """Bag must exist; numbers positive; preset known."""
    from rotorcm.apps.cli._bagcli import bag_not_found
    from rotorcm.bearings import available_presets

    missing = bag_not_found(args.bag) or bag_not_found(args.baseline, "baseline bag")
    if missing:
        return missing
    if args.rpm is not None and not args.rpm > 0:
        return f"--rpm must be > 0, got {args.rpm}"
    if args.window_s is not None and not args.window_s > 0:
        return f"--window-s must be > 0, got {args.window_s}"
    if args.peaks < 0:
        return f"--peaks must be >= 0, got {args.peaks}"
    if args.bearing is not None and args.bearing not in available_presets():
        return f"unknown bearing preset {args.bearing!r}: valid {', '.join(available_presets())}"
    return None


def _bearing_name(args: argparse.Namespace, custom: dict[str, object]) -> tuple[str, str]:
    if args.bearing:
        return args.bearing, "--bearing"
    for key, value in custom.items():
        if isinstance(value, dict):
            name = value.get("bearing") or value.get("bearing_preset")
            if isinstance(name, str):
                return name, f"custom_data {key}"
    return "jis6306", "default"


def _default_segment_s(rec, shaft_hz: float | None) -> float:
    """75 shaft turns, at least 1 s, at most half the record (1 s if the speed is unknown)."""
    from fault_analyzer_node.keyphasor import shaft_speed_from_keyphasors

    f_s = shaft_hz
    if f_s is None and rec.shaft is not None:
        kp = rec.shaft.keyphasor_ns
        f_s = (shaft_speed_from_keyphasors(kp * 1e-9) if kp.size > 1
               else rec.shaft.shaft_speed_hz)
    if not f_s or f_s <= 0:
        return 1.0
    return min(max(1.0, 75.0 / f_s), rec.block.duration_s / 2)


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


def run(args: argparse.Namespace) -> int:
    """Analyze and print (text or JSON)."""
    from fault_analyzer_node._input import channel_list
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.offline import (
        read_bag_record,
        read_bag_records,
        rotor_from_custom_data,
    )
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.bearings import load_preset

    with quiet_bag_warnings():
        records = ([read_bag_record(args.bag, topic=args.topic)] if args.topic
                   else read_bag_records(args.bag))
    rec = records[0]
    name, source = _bearing_name(args, rec.custom_data)
    bearing = load_preset(name)
    shaft_hz = args.rpm / 60.0 if args.rpm is not None else None
    cfg = AnalyzerConfig(window_s=min(args.window_s or _default_segment_s(rec, shaft_hz),
                                      rec.block.duration_s),
                         fluid_film=rec.custom_data.get("rotorcm.model") == "gas_journal",
                         journal_channels=channel_list(args.journal_channels),
                         rotor=rotor_from_custom_data(rec.custom_data))
    baseline = (_baseline(args, bearing, cfg, shaft_hz, [r.topic for r in records])
                if args.baseline else None)
    blocks = [r.block for r in records]
    stream = sum((r.sensor for r in records[1:]), records[0].sensor)
    d = analyze(blocks if len(blocks) > 1 else blocks[0], bearing=bearing, shaft=rec.shaft,
                shaft_hz=shaft_hz, config=cfg, channel=args.channel, baseline=baseline,
                stream_health=stream)
    notes = [*(n for r in records for n in r.notes), *d.notes]
    for note in notes:
        print(f"WARNING: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps(d.as_json(notes), indent=2))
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
    print(f"strongest peaks (of {len(d.peaks)}):")
    for p in sorted(d.peaks, key=lambda q: -float(q["snr"]))[: args.peaks]:
        print(f"  {float(p['freq_hz']):10.3f} Hz  {p['spectrum']:9s} "
              f"amp {float(p['amplitude']):.4g}  SNR {float(p['snr']):6.1f}  {p['label'] or '-'}")
    for note in notes:
        print(f"note: {note}")
    return 0
