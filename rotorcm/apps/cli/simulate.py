"""``rotorcm simulate``: simulate a rotor-bearing model and write a rosbag2 MCAP bag."""

from __future__ import annotations

import argparse
import math
import sys

from rotor_sim_node.models import ModelKind, model_param_specs

HELP = "simulate a rotor-bearing model and write a rosbag2 MCAP bag"


def _keys_help(model: str = ModelKind.BALL_BEARING.value) -> str:
    """The ``--set`` keys of ``model`` (what ``--help`` lists after the options)."""
    if ModelKind(model) is ModelKind.GAS_JOURNAL:
        lines = ["--set keys of the gas_journal model (flat names; SI units; ranges checked "
                 "by the model):"]
        for spec in model_param_specs(ModelKind.GAS_JOURNAL):
            lines.append(f"  {spec.name:34s} {spec.unit:8s} default {spec.default}  "
                         f"{spec.description}")
        return "\n".join(lines)
    lines = ["--set keys (flat parameter names; SI units; ball_bearing model, jis6306 defaults;"
             " `rotorcm simulate --model gas_journal --help` lists the gas_journal keys):"]
    from rotor_sim_node.params import describe_params

    for info in describe_params():
        lines.append(f"  {info.key:34s} {info.unit:8s} {info.allowed:22s} default {info.default}"
                     f"  {info.doc}")
    return "\n".join(lines)


class _ModelChoice(argparse.Action):
    """``--model``: stores the model and makes ``--help`` (given after it) list its keys."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        parser.epilog = _keys_help(str(values))


DESCRIPTION = HELP + (".\n\nExample: rotorcm simulate --preset jis6306 --set "
                      "inner_waviness_pmax_m=1e-6 --set inner_waviness_order=9 --set "
                      "eccentricity_m=0 --duration 10 --sample-rate 5000 --out bags/iw9\n\n")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm simulate``."""
    parser.description = DESCRIPTION
    parser.epilog = _keys_help()
    parser.add_argument("--model", default="ball_bearing", choices=[k.value for k in ModelKind],
                        action=_ModelChoice,
                        help="simulator model; --help after it lists its --set keys")
    parser.add_argument("--preset", default="jis6306", help="bearing/rotor preset")
    parser.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                        help="set a model parameter (repeatable; keys below)")
    parser.add_argument("--speed-rpm", type=float, help="shaft speed (rpm), shortcut for the "
                        "model's speed key")
    parser.add_argument("--duration", type=float, required=True, help="recorded duration (s)")
    parser.add_argument("--discard", type=float, default=0.0, help="transient discarded first (s)")
    parser.add_argument("--sample-rate", type=float, default=None,
                        help="sensor sample rate (Hz), default 20000; gas_journal samples at "
                        "its step rate divided by an integer: the default becomes the nearest "
                        "such rate (a note says which) and 0 selects the step rate itself "
                        "(the ball_bearing model has no native rate: give a rate > 0)")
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
    rate = args.sample_rate
    if args.discard < 0 or (rate is not None and rate < 0) or args.chunk_samples < 1:
        return "--discard and --sample-rate must be >= 0 and --chunk-samples >= 1"
    if rate == 0 and args.model == ModelKind.BALL_BEARING.value:
        return ("--sample-rate 0 (the model's native rate) exists for --model gas_journal "
                "only; the ball_bearing model needs a rate > 0 Hz (default 20000)")
    if args.start_ns is not None and args.start_ns < 0:
        return f"--start-ns must be >= 0 ns since the epoch, got {args.start_ns}"
    from pathlib import Path

    if Path(args.out).exists():
        return f"output {args.out} already exists"
    return None


def run(args: argparse.Namespace) -> int:
    """Simulate and write the bag; prints a one-line summary (and notes on stderr).

    A run that fails or is interrupted removes the bag it was writing.
    """
    from rotor_sim_node.recording import record_simulation
    from rotorcm.apps.cli._output import new_output
    from rotorcm.signals import parse_sensors

    tty = sys.stderr.isatty()

    def progress(frac: float) -> None:
        if tty:
            sys.stderr.write(f"\rsimulating {100 * frac:5.1f} %")
            sys.stderr.flush()

    with new_output(args.out):
        rec = record_simulation(args.out, model=args.model, preset=args.preset,
                                overrides=_overrides(args), duration_s=args.duration,
                                sample_rate_hz=args.sample_rate, discard_s=args.discard,
                                chunk_samples=args.chunk_samples, start_ns=args.start_ns,
                                frame_id=args.machine_id, compression=args.compression,
                                sensors=parse_sensors(args.sensors), progress=progress)
    if tty:
        sys.stderr.write("\n")
    for note in rec.notes:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {rec.path}: {rec.n_chunks} chunks x {rec.n_topics} topics, "
          f"{rec.duration_s:.3f} s at {rec.sample_rate_hz:g} Hz, simulated in {rec.wall_s:.1f} s "
          f"({rec.duration_s / max(rec.wall_s, 1e-9):.1f}x real time)")
    return 0
