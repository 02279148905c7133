"""``rotorcm launch FILE.yaml``: start nodes as child processes; Ctrl-C stops them all."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import threading
import time

from rotorcm.launch import LaunchError, load_launch_file

HELP = "start the simulator and analyzer nodes together from a YAML file"
DESCRIPTION = HELP + "\n\n" + (__import__("rotorcm.launch").launch.__doc__ or "")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm launch``."""
    parser.add_argument("file", help="launch YAML (see format above)")
    parser.add_argument("--duration-s", type=float, default=0.0,
                        help="stop all nodes after this many seconds (0 = run until Ctrl-C)")
    parser.add_argument("--grace-s", type=float, default=5.0,
                        help="seconds to wait after SIGINT before killing a node")


def validate(args: argparse.Namespace) -> str | None:
    """Durations must be non-negative."""
    if args.duration_s < 0 or args.grace_s < 0:
        return "--duration-s and --grace-s must be >= 0"
    return None


def _pump(label: str, stream) -> None:
    for line in iter(stream.readline, ""):
        sys.stdout.write(f"[{label}] {line}")
        sys.stdout.flush()


def stop_all(procs: list[subprocess.Popen], grace_s: float) -> None:
    """SIGINT every child, wait up to ``grace_s``, then SIGKILL the ones still alive."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace_s
    for p in procs:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run(args: argparse.Namespace) -> int:
    """Start every node, forward their output with a prefix, stop them on Ctrl-C/SIGTERM.

    Raises
    ------
    LaunchError
        A node's command cannot be started (missing, not executable); the nodes already
        started are stopped first.
    """
    specs = load_launch_file(args.file)
    procs: list[subprocess.Popen] = []
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    try:
        for spec in specs:
            print(f"[launch] starting {spec.label}: {' '.join(spec.argv())}", flush=True)
            try:
                p = subprocess.Popen(spec.argv(), stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, env=env)
            except OSError as exc:  # missing, not executable, a directory: the ones started stop
                msg = (f"cannot start node {spec.label}: {spec.argv()[0]}: "
                       f"{exc.strerror or type(exc).__name__}")
                raise LaunchError(msg) from None
            procs.append(p)
            threading.Thread(target=_pump, args=(spec.label, p.stdout), daemon=True).start()
        t_end = time.monotonic() + args.duration_s if args.duration_s else None
        while not stop.is_set():
            if any(p.poll() is not None for p in procs):
                dead = [s.label for s, p in zip(specs, procs, strict=True) if p.poll() is not None]
                print(f"[launch] node(s) exited: {', '.join(dead)}; stopping the rest",
                      flush=True)
                break
            if t_end is not None and time.monotonic() >= t_end:
                break
            stop.wait(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        stop_all(procs, args.grace_s)
    codes = [p.returncode for p in procs]
    print(f"[launch] stopped {len(procs)} node(s), exit codes {codes}", flush=True)
    return 0 if all(c in (0, -2, 130) for c in codes) else 1
