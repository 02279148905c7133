"""Shared helpers of the bag subcommands (record, play, info, repair)."""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["add_domain_argument", "bag_not_found", "quiet_bag_warnings", "ros_context",
           "stop_on_signals", "warnings_to_stderr"]


def bag_not_found(path: str | None, what: str = "bag") -> str | None:
    """``validate`` message when the bag ``path`` does not exist (None if it does, or if no
    path was given): ``"<what> not found: <path>"``."""
    from pathlib import Path

    if path is None or Path(path).exists():
        return None
    return f"{what} not found: {path}"


@contextlib.contextmanager
def warnings_to_stderr() -> Iterator[None]:
    """Show ``rotorcm.bag`` warnings as ``WARNING: ...`` lines on stderr."""
    log = logging.getLogger("rotorcm")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(levelname)s: %(message)s"))
    log.addHandler(handler)
    old_propagate = log.propagate
    log.propagate = False
    try:
        yield
    finally:
        log.removeHandler(handler)
        log.propagate = old_propagate


@contextlib.contextmanager
def quiet_bag_warnings() -> Iterator[None]:
    """For commands that report problems themselves: bag warnings at most once, on stderr."""
    with warnings_to_stderr():
        yield


@contextlib.contextmanager
def stop_on_signals(stop: Callable[[], None]) -> Iterator[None]:
    """Call ``stop()`` on SIGINT/SIGTERM (main thread only); restore the handlers after."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}

    def handler(signum: int, frame: object) -> None:
        stop()

    for sig in (signal.SIGINT, signal.SIGTERM):
        previous[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def ros_context(domain_id: int | None, ros_args: list[str] | None = None) -> Iterator[Any]:
    """A fresh rclpy Context (no rclpy signal handlers), shut down on exit.

    ``ros_args`` are the words after ``--ros-args`` (remaps such as ``-r __ns:=/m1``,
    parameters such as ``-p use_sim_time:=true``), as ``rotorcm launch`` passes them.
    """
    import os

    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from rotorcm.ros.main import default_discovery_range

    note = default_discovery_range(os.environ)  # as the nodes: LOCALHOST unless chosen
    if note:
        print(f"note: {note}", file=sys.stderr)
    ctx = Context()
    args = ["rotorcm", "--ros-args", *ros_args] if ros_args else []
    rclpy.init(context=ctx, args=args, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


def add_domain_argument(parser: argparse.ArgumentParser) -> None:
    """``--domain-id`` (default: ROS_DOMAIN_ID or 0) and a trailing ``--ros-args ...``."""
    parser.add_argument("--domain-id", type=int, default=None, metavar="N",
                        help="DDS domain id (default: $ROS_DOMAIN_ID or 0)")
    parser.add_argument("--ros-args", nargs=argparse.REMAINDER, default=None, dest="ros_args",
                        metavar="ARG", help="ROS arguments (e.g. -r __ns:=/machine1 "
                        "-p use_sim_time:=true), as rotorcm launch passes them; must be last")
