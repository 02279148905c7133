"""``rotorcm view [BAG]``: a Foxglove live view of the ROS graph, or of a bag without ROS.

Starts a Foxglove WebSocket server (foxglove-sdk; default ws://127.0.0.1:8765). In
Foxglove: "Open connection" -> "Foxglove WebSocket" -> that URL, then import the layout
docs/foxglove/rotorcm_layout.json (installed as share/rotorcm/foxglove/rotorcm_layout.json).

Without BAG every topic of the running graph is served with its ros2msg schema and its
CDR payloads (subscribed raw, with the QoS its publishers offer). With BAG the bag is
replayed the same way, paced as recorded (--rate), and analysed on the way when it holds
only sensor topics. Beside the suite's topics come plot-ready JSON channels:
<topic>/samples (vibration, one record per decimated sample: time traces, orbit),
analysis/spectrum/xy and analysis/envelope_spectrum/xy (frequency vs amplitude with 1X,
VC, BPFO, BPFI stems), analysis/poincare/xy (scatter), analysis/fault_report/text.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time

from rotorcm.apps.cli._bagcli import (
    add_domain_argument,
    bag_not_found,
    ros_context,
    stop_on_signals,
    warnings_to_stderr,
)

HELP = "serve the live ROS graph or a bag to Foxglove (WebSocket, default port 8765)"
DESCRIPTION = __doc__


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm view``."""
    from rotorcm.apps.view.bridge import DEFAULT_PORT

    parser.add_argument("bag", nargs="?", default=None,
                        help="bag to serve (default: the live ROS graph)")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1, this machine only; "
                             "0.0.0.0 = every interface: anyone on the network can watch)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT,
                        help=f"TCP port (default {DEFAULT_PORT}; 0 = any free port)")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="live: serve only these topics (default all)")
    parser.add_argument("--exclude", nargs="+", default=[], metavar="TOPIC",
                        help="live: topics never served")
    parser.add_argument("--rate", type=float, default=1.0,
                        help="bag: replay speed (1 = as recorded, 0 = as fast as possible)")
    parser.add_argument("--loop", action="store_true", help="bag: replay again and again")
    parser.add_argument("--no-wait", action="store_true",
                        help="bag: start at once (default: when Foxglove first subscribes)")
    parser.add_argument("--no-analysis", action="store_true",
                        help="bag: do not analyse a bag that holds only sensor topics")
    parser.add_argument("--bearing", default="",
                        help="bearing preset of the lines and of a bag's analysis (default: "
                             "the bag's, else jis6306)")
    parser.add_argument("--window-s", type=float, default=2.0,
                        help="bag: analysed window (s, default 2)")
    parser.add_argument("--hop-s", type=float, default=0.5,
                        help="bag: time between analyses (s, default 0.5)")
    parser.add_argument("--max-sample-rate-hz", type=float, default=500.0,
                        help="rate of the per-sample vibration records (Hz, default 500; "
                             "faster streams are block-averaged)")
    parser.add_argument("--max-frequency-hz", type=float, default=0.0,
                        help="crop the XY spectra at this frequency (Hz; 0 = all)")
    parser.add_argument("--duration-s", type=float, default=0.0,
                        help="stop after this many seconds (0 = until Ctrl-C)")
    add_domain_argument(parser)


def validate(args: argparse.Namespace) -> str | None:
    """Bag exists; numbers in range; bearing preset known."""
    from rotorcm.bearings import available_presets

    missing = bag_not_found(args.bag)
    if missing:
        return missing
    if not 0 <= args.port <= 65535:
        return f"--port must be in 0..65535, got {args.port}"
    if args.rate < 0 or args.duration_s < 0:
        return "--rate and --duration-s must be >= 0"
    if not args.max_sample_rate_hz > 0 or args.max_frequency_hz < 0:
        return "--max-sample-rate-hz must be > 0 and --max-frequency-hz >= 0"
    if not (args.window_s > 0 and args.hop_s > 0):
        return "--window-s and --hop-s must be > 0"
    if args.bearing and args.bearing not in available_presets():
        return (f"unknown bearing preset {args.bearing!r}: valid "
                f"{', '.join(available_presets())}")
    return None


def layout_path() -> str:
    """The shipped Foxglove layout: the installed share/rotorcm copy, else the repo's."""
    from pathlib import Path

    from rotorcm.paths import repo_root

    for root in (Path(sys.prefix) / "share" / "rotorcm", repo_root() / "docs"):
        p = root / "foxglove" / "rotorcm_layout.json"
        if p.is_file():
            return str(p)
    return "docs/foxglove/rotorcm_layout.json"


def _settings(args: argparse.Namespace):
    from rotorcm.apps.view.bridge import BridgeSettings

    return BridgeSettings(host=args.host, port=args.port,
                          max_sample_rate_hz=args.max_sample_rate_hz,
                          max_frequency_hz=args.max_frequency_hz,
                          bearing=args.bearing or "jis6306")


def _announce(bridge, what: str) -> None:
    print(f"Foxglove: serving {what} on {bridge.url} (Open connection -> Foxglove WebSocket); "
          f"layout {layout_path()}; Ctrl-C to stop", flush=True)


def run(args: argparse.Namespace) -> int:
    """Serve until Ctrl-C / SIGTERM / --duration-s (a bag without --loop: until its end)."""
    from rotorcm.apps.view.bridge import FoxgloveBridge

    stop = threading.Event()
    deadline = time.monotonic() + args.duration_s if args.duration_s else None
    with warnings_to_stderr(), stop_on_signals(stop.set):
        if args.bag is not None:
            return _serve_bag(args, stop, deadline)
        with FoxgloveBridge(_settings(args)) as bridge:
            return _serve_graph(args, bridge, stop, deadline)


def _serve_bag(args: argparse.Namespace, stop: threading.Event, deadline: float | None) -> int:
    from rotorcm.apps.view.bag_source import BagSource, ReplaySettings
    from rotorcm.apps.view.bridge import FoxgloveBridge

    replay = ReplaySettings(rate=args.rate, loop=args.loop, analyze=not args.no_analysis,
                            window_s=args.window_s, hop_s=args.hop_s, bearing=args.bearing)
    # no playback_time_range: it would offer Foxglove play/pause/seek controls, which this
    # replay does not implement (it paces itself by --rate)
    with FoxgloveBridge(_settings(args)) as bridge:
        source = BagSource(args.bag, bridge, replay)
        timer = None
        if deadline is not None:
            timer = threading.Timer(max(0.0, deadline - time.monotonic()), stop.set)
            timer.daemon = True
            timer.start()
        try:
            analysed = (f"; analysing {source.analysed_topic} on the way"
                        if source.analysed_topic else "")
            _announce(bridge, f"bag {args.bag} ({len(source.served)} topics{analysed})")
            if not args.no_wait:
                print("waiting for Foxglove to subscribe ...", flush=True)
                if not bridge.wait_for_subscriber(stop=stop.is_set):
                    return 0
            stats = source.play(stop)
            print(f"sent {stats.messages} messages in {stats.passes} pass(es), "
                  f"{stats.analysed_windows} analysed windows", flush=True)
            if not stop.is_set():
                until = "Ctrl-C" if deadline is None else "--duration-s"
                print(f"end of the bag; serving the last messages until {until}", flush=True)
                stop.wait()
        finally:
            if timer is not None:
                timer.cancel()
            source.close()
    return 0


def _serve_graph(args: argparse.Namespace, bridge, stop: threading.Event,
                 deadline: float | None) -> int:
    from rclpy.executors import MultiThreadedExecutor

    from rotorcm.apps.view.ros_source import GraphSource

    with ros_context(args.domain_id, args.ros_args) as ctx:
        source = GraphSource(bridge, topics=args.topics, exclude=args.exclude, context=ctx)
        executor = MultiThreadedExecutor(context=ctx)
        executor.add_node(source)
        _announce(bridge, "the ROS graph")
        try:
            while not stop.is_set() and ctx.ok():
                if deadline is not None and time.monotonic() >= deadline:
                    break
                executor.spin_once(timeout_sec=0.05)
        finally:
            executor.shutdown(timeout_sec=1.0)
            source.destroy_node()
    served = ", ".join(f"{t} ({n})" for t, n in sorted(source.counts.items())) or "none"
    print(f"served topics (messages): {served}", flush=True)
    return 0
