"""``rotorcm simulate``: simulate a rotor-bearing model and write a rosbag2 MCAP bag."""

from __future__ import annotations

import argparse
import math
import sys

from rotor_sim_node.models import ModelKind, model_param_specs

HELP = "simulate a rotor-bearing model and write a rosbag2 MCAP bag"


def _keys_help() -> str:
    lines = ["--set keys (flat parameter names; SI units; ball_bearing model, jis6306 defaults):"]
    from rotor_sim_node.params import describe_params

    for info in describe_params():
        lines.append(f"  {info.key:34s} {info.unit:8s} {info.allowed:22s} default {info.default}"
                     f"  {info.doc}")
    lines.append("\n--set keys of the gas_journal model (ranges checked by the model):")
    for spec in model_param_specs(ModelKind.GAS_JOURNAL):
        lines.append(f"  {spec.name:34s} {spec.unit:8s} default {spec.default}  "
                     f"{spec.description}")
    return "\n".join(lines)


DESCRIPTION = HELP + (".\n\nExample: rotorcm simulate --preset jis6306 --set "
                      "inner_waviness_pmax_m=1e-6 --set inner_waviness_order=9 --set "
                      "eccentricity_m=0 --duration 10 --sample-rate 5000 --out bags/iw9\n\n")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm simulate``."""
    parser.description = DESCRIPTION
    parser.epilog = _keys_help()
    parser.add_argument("--model", default="ball_bearing", choices=[k.value for k in ModelKind])
    parser.add_argument("--preset", default="jis6306", help="bearing/rotor preset")
    parser.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                        help="set a model parameter (repeatable; keys below)")
    parser.add_argument("--speed-rpm", type=float, help="shaft speed (rpm), shortcut for the "
                        "model's speed key")
    parser.add_argument("--duration", type=float, required=True, help="recorded duration (s)")
    parser.add_argument("--discard", type=float, default=0.0, help="transient discarded first (s)")
    parser.add_argument("--sample-rate", type=float, default=20000.0,
                        help="sensor sample rate (Hz; 0 = model's native rate), default 20000")
    parser.add_argument("--chunk-samples", type=int, default=1000, help="samples per message")
    parser.add_argument("--start-ns", type=int, help="stamp of the first sample (ns since epoch;"
                        " default now), for reproducible bags")
    parser.add_argument("--machine-id", default="machine", help="frame id of the chunks")
    parser.add_argument("--compression", default="none", choices=["none", "zstd", "lz4"])
    parser.add_argument("--sensors", default="displacement,velocity", metavar="Q[,Q]",
                        help="vibration quantities written, comma-separated: displacement, "
                             "velocity, acceleration (ball_bearing model; sensor noise by "
                             "--set noise_acceleration_m_per_s2=...); default "
                             "displacement,velocity")
    parser.add_argument("--out", "-o", required=True, help="bag directory to create")


def _overrides(args: argparse.Namespace) -> dict[str, str | float]:
    out: dict[str, str | float] = {}
    for item in args.sets:
        key, _, value = item.partition("=")
        out[key.strip()] = value.strip()
    if args.speed_rpm is not None:
        if args.model == ModelKind.GAS_JOURNAL.value:
            out["speed_rad_s"] = args.speed_rpm * 2 * math.pi / 60
        else:
            out["shaft_speed_hz"] = args.speed_rpm / 60
    return out


def validate(args: argparse.Namespace) -> str | None:
    """Durations, rate and KEY=VALUE syntax."""
    bad = [s for s in args.sets if "=" not in s or not s.partition("=")[0].strip()]
    if bad:
        return f"--set expects KEY=VALUE, got {bad[0]!r}"
    if not args.duration > 0:
        return f"--duration must be > 0 s, got {args.duration}"
    from rotorcm.errors import ParameterError
    from rotorcm.signals import parse_sensors

    try:
        parse_sensors(args.sensors, name="--sensors")
    except ParameterError as exc:
        return str(exc)
    if args.discard < 0 or args.sample_rate < 0 or args.chunk_samples < 1:
        return "--discard and --sample-rate must be >= 0 and --chunk-samples >= 1"
    from pathlib import Path

    if Path(args.out).exists():
        return f"output {args.out} already exists"
    return None


def run(args: argparse.Namespace) -> int:
    """Simulate and write the bag; prints a one-line summary."""
    from rotor_sim_node.recording import record_simulation
    from rotorcm.signals import parse_sensors

    tty = sys.stderr.isatty()

    def progress(frac: float) -> None:
        if tty:
            sys.stderr.write(f"\rsimulating {100 * frac:5.1f} %")
            sys.stderr.flush()

    rec = record_simulation(args.out, model=args.model, preset=args.preset,
                            overrides=_overrides(args), duration_s=args.duration,
                            sample_rate_hz=args.sample_rate, discard_s=args.discard,
                            chunk_samples=args.chunk_samples, start_ns=args.start_ns,
                            frame_id=args.machine_id, compression=args.compression,
                            sensors=parse_sensors(args.sensors), progress=progress)
    if tty:
        sys.stderr.write("\n")
    print(f"wrote {rec.path}: {rec.n_chunks} chunks x {rec.n_topics} topics, "
          f"{rec.duration_s:.3f} s at {rec.sample_rate_hz:g} Hz, simulated in {rec.wall_s:.1f} s "
          f"({rec.duration_s / max(rec.wall_s, 1e-9):.1f}x real time)")
    return 0
