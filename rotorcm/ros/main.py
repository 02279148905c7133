"""The Jazzy ``main()`` shell shared by the node console scripts."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, MutableMapping

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

from rotorcm.errors import RotorcmError
from rotorcm.ros.params import warn_undeclared

__all__ = ["DISCOVERY_VAR", "MANAGED_FLAG", "default_discovery_range", "run_node",
           "split_managed_flag"]

#: Jazzy's discovery range variable (replaces ROS_LOCALHOST_ONLY)
DISCOVERY_VAR = "ROS_AUTOMATIC_DISCOVERY_RANGE"
#: console flag of the node scripts that starts the managed (lifecycle) form of the node
MANAGED_FLAG = "--managed"


def split_managed_flag(argv: list[str]) -> tuple[bool, list[str]]:
    """``(managed, argv without the flag)``: whether :data:`MANAGED_FLAG` appears before
    ``--ros-args`` (after it, arguments belong to ROS and are left alone).

    >>> split_managed_flag(["rotor_sim_node", "--managed", "--ros-args", "-p", "a:=1"])
    (True, ['rotor_sim_node', '--ros-args', '-p', 'a:=1'])
    """
    end = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    head = argv[:end]
    return MANAGED_FLAG in head, [a for a in head if a != MANAGED_FLAG] + argv[end:]


def default_discovery_range(environ: MutableMapping[str, str]) -> str | None:
    """Set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in ``environ`` when it is unset or
    empty; return the start-up note to log then (None when the user chose a range).

    Any participant on a reachable DDS domain can set parameters, call services and publish
    data (``docs/security.md``); LOCALHOST keeps the nodes off the network unless the user
    asks for ``SUBNET``.
    """
    if environ.get(DISCOVERY_VAR):
        return None
    environ[DISCOVERY_VAR] = "LOCALHOST"
    return (f"{DISCOVERY_VAR} was unset: discovery limited to this host (LOCALHOST); set "
            f"{DISCOVERY_VAR}=SUBNET to reach other machines (docs/security.md)")


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """``rclpy.init`` / build / spin (multi-threaded) / ``destroy_node`` + ``try_shutdown``.

    Before ``rclpy.init`` the discovery range defaults to LOCALHOST
    (:func:`default_discovery_range`, said in the log). After the node is built, start-up
    overrides it did not declare are warned about. Ctrl-C and external shutdown end it with
    0; an invalid start-up override (a RotorcmError, or rclpy's own parameter error) prints
    one ``ERROR: ...`` line and returns 1, with no traceback.
    """
    note = default_discovery_range(os.environ)
    try:
        rclpy.init(args=args)
    except _rclpy.RCLError as exc:  # malformed --ros-args (e.g. "-p name" without ":=")
        print(f"ERROR: invalid ROS arguments: {str(exc).split(', at ')[0]}", file=sys.stderr)
        return 1
    node = None
    try:
        node = factory()
        if note:
            node.get_logger().info(note)
        warn_undeclared(node)
        executor = MultiThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RotorcmError, ParameterException) as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
