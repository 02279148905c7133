"""``rotorcm launch FILE.yaml``: start nodes as child processes; Ctrl-C stops them all."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace

from rotorcm.launch import LaunchError, NodeSpec, load_launch_file

HELP = "start the simulator and analyzer nodes together from a YAML file"
#: states ``--lifecycle-state`` may bring the managed nodes to (rotorcm.ros.lifecycle.STEPS;
#: spelled out so that ``rotorcm --help`` does not import rclpy)
LIFECYCLE_STATES = ("active", "inactive", "unconfigured")
DESCRIPTION = HELP + "\n\n" + (__import__("rotorcm.launch").launch.__doc__ or "")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm launch``."""
    parser.add_argument("file", help="launch YAML (see format above)")
    parser.add_argument("--duration-s", type=float, default=0.0,
                        help="stop all nodes after this many seconds (0 = run until Ctrl-C)")
    parser.add_argument("--grace-s", type=float, default=5.0,
                        help="seconds to wait after SIGINT before killing a node")
    parser.add_argument("--managed", action="store_true",
                        help="start every node as a managed (lifecycle) node, as if each entry "
                             "said 'managed: true'")
    parser.add_argument("--lifecycle-state", choices=LIFECYCLE_STATES, default="active",
                        help="state the managed nodes are brought to, one after the other in "
                             "the order of the file (default: active; unconfigured: leave "
                             "them to a lifecycle manager)")
    parser.add_argument("--lifecycle-timeout-s", type=float, default=60.0,
                        help="seconds to wait for each managed node's services and answers")


def validate(args: argparse.Namespace) -> str | None:
    """Durations must be non-negative."""
    if args.duration_s < 0 or args.grace_s < 0:
        return "--duration-s and --grace-s must be >= 0"
    if args.lifecycle_timeout_s <= 0:
        return "--lifecycle-timeout-s must be > 0"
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


def bring_up_managed(specs: list[NodeSpec], state: str, timeout_s: float) -> None:
    """Configure (and activate) the managed nodes of ``specs`` in order, from a plain
    client node in its own context (same domain and discovery range as the children).

    Raises
    ------
    LifecycleError
        A node's lifecycle services did not appear or a transition failed.
    """
    targets = [s.fully_qualified_name for s in specs if s.managed]
    if not targets or state == "unconfigured":
        return
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    from rotorcm.ros.lifecycle import bring_up

    ctx = Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("rotorcm_launch_lifecycle", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        bring_up(node, targets, state=state, timeout_s=timeout_s,
                 say=lambda line: print(f"[launch] {line}", flush=True))
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        ctx.try_shutdown()
        spin.join(timeout=5.0)


def run(args: argparse.Namespace) -> int:
    """Start every node, forward their output with a prefix, stop them on Ctrl-C/SIGTERM.

    Raises
    ------
    LaunchError
        A node's command cannot be started (missing, not executable); the nodes already
        started are stopped first.
    LifecycleError
        A managed node could not be configured or activated (all nodes are stopped first).
    """
    specs = load_launch_file(args.file)
    if getattr(args, "managed", False):
        specs = [replace(s, managed=True) for s in specs]
    procs: list[subprocess.Popen] = []
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    if any(s.managed for s in specs):  # the children and the lifecycle client must agree
        from rotorcm.ros.main import default_discovery_range

        note = default_discovery_range(os.environ)
        if note:
            print(f"[launch] note: {note}", flush=True)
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
        bring_up_managed(specs, getattr(args, "lifecycle_state", "active"),
                         getattr(args, "lifecycle_timeout_s", 60.0))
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
