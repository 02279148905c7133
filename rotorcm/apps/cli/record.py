"""``rotorcm record``: record ROS 2 topics to a rosbag2-compatible MCAP bag."""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

from rotorcm.apps.cli._bagcli import (
    add_domain_argument,
    ros_context,
    stop_on_signals,
    warnings_to_stderr,
)

HELP = "record ROS 2 topics to a rosbag2-compatible MCAP bag"
DESCRIPTION = (
    "Record topics (raw CDR, publishers' QoS offers, receive/source stamps) into a new\n"
    "bag directory (metadata.yaml v9 + <name>_0.mcap), like `ros2 bag record -s mcap`.\n"
    "Stops cleanly on Ctrl-C / SIGTERM; after a SIGKILL run `rotorcm repair BAG`.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm record``."""
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-a", "--all", action="store_true", dest="all_topics",
                        help="record every topic, including ones that appear later")
    parser.add_argument("-o", "--output", required=True, metavar="BAG",
                        help="bag directory to create")
    parser.add_argument("--compression", choices=["none", "zstd", "lz4"], default="none",
                        help="MCAP chunk compression (default none, as rosbag2)")
    parser.add_argument("--exclude", nargs="+", default=[], metavar="TOPIC",
                        help="topics never recorded")
    parser.add_argument("--skip-noise", action="store_true",
                        help="with --all: skip /rosout and /parameter_events")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="log time from /clock instead of the receive time stamp")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="stop after S seconds of wall time")
    parser.add_argument("--flush-period", type=float, default=0.1, metavar="S",
                        help="close the open chunk every S s (bounds what a SIGKILL loses; "
                        "default 0.1; 0 = only full chunks)")
    add_domain_argument(parser)


def validate(args: argparse.Namespace) -> str | None:
    """Topics or --all; a new output path; positive durations."""
    if not args.topics and not args.all_topics:
        return "give topics to record or --all"
    if args.topics and args.all_topics:
        return "give either topics or --all, not both"
    if Path(args.output).exists():
        return f"output bag {args.output} already exists"
    if args.duration is not None and not args.duration > 0:
        return f"invalid --duration {args.duration}: allowed > 0 s"
    if not args.flush_period >= 0:
        return f"invalid --flush-period {args.flush_period}: allowed >= 0 s"
    return None


def run(args: argparse.Namespace) -> int:
    """Record until Ctrl-C, SIGTERM or --duration; print the counts."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from rotorcm.ros.recorder import Recorder

    stop = threading.Event()
    with warnings_to_stderr(), ros_context(args.domain_id, args.ros_args) as ctx:
        recorder = Recorder(
            args.output, topics=args.topics, all_topics=args.all_topics,
            compression=args.compression, exclude=args.exclude, skip_noise=args.skip_noise,
            flush_period_s=args.flush_period, context=ctx,
            parameter_overrides=[Parameter("use_sim_time", value=True)] if args.use_sim_time
            else [])
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(recorder)
        deadline = None if args.duration is None else time.monotonic() + args.duration
        print(f"recording to {args.output} (Ctrl-C to stop)", flush=True)
        try:
            with stop_on_signals(stop.set):
                while not stop.is_set() and ctx.ok():
                    if deadline is not None and time.monotonic() >= deadline:
                        break
                    executor.spin_once(timeout_sec=0.05)
        finally:
            counts = recorder.stop()
            executor.shutdown(timeout_sec=1.0)
            recorder.destroy_node()
    print(f"recorded {sum(counts.values())} messages on {len(counts)} topics to {args.output}")
    for name, count in sorted(counts.items()):
        print(f"  {name}: {count}")
    for line in recorder.drops.report():
        print(f"  dropped vibration samples: {line}")
    return 0
