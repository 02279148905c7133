"""In-process ROS graph for tests: one Context per test, one executor in a thread.

Pattern verified in ros-conventions §2: ``rclpy.init(context=ctx, args=[],
domain_id=...)``, a ``MultiThreadedExecutor(context=ctx)`` spun in a daemon thread,
teardown = executor shutdown, destroy nodes, join the thread, ``ctx.try_shutdown()``.
"""

from __future__ import annotations

import itertools
import os
import sys
import threading
import time
from collections.abc import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from rotorcm.ros.lifecycle import LifecycleClient
from rotorcm.ros.main import default_discovery_range

__all__ = ["LifecycleClient", "RosGraph", "advertised", "next_domain_id", "wait_for"]

_counter = itertools.count()


def next_domain_id() -> int:
    """A Fast DDS-safe domain id (1..100) that differs per process and per call."""
    return 1 + (os.getpid() * 7 + next(_counter)) % 100


def wait_for(predicate: Callable[[], bool], timeout_s: float, poll_s: float = 0.01) -> bool:
    """Poll ``predicate`` until true or ``timeout_s`` of wall time passed (monotonic)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(poll_s)
    return bool(predicate())


class RosGraph:
    """Nodes of one test, in their own context and domain, spun by one executor thread.

    Parameters
    ----------
    domain_id : int, optional
        DDS domain (default: :func:`next_domain_id`).
    num_threads : int
        Executor threads.
    """

    def __init__(self, domain_id: int | None = None, num_threads: int = 4) -> None:
        self.domain_id = next_domain_id() if domain_id is None else int(domain_id)
        note = default_discovery_range(os.environ)  # as the nodes: LOCALHOST unless chosen
        if note:
            print(f"note: {note}", file=sys.stderr)
        self.context = Context()
        rclpy.init(context=self.context, args=[], domain_id=self.domain_id)
        self.executor = MultiThreadedExecutor(num_threads=num_threads, context=self.context)
        self.nodes: list[Node] = []
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    def node(self, name: str, **kwargs: object) -> Node:
        """Create a plain helper node in this graph's context and add it."""
        return self.add(Node(name, context=self.context, **kwargs))  # type: ignore[arg-type]

    def add(self, node: Node) -> Node:
        """Add ``node`` (created with ``context=self.context``) to the executor."""
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def start(self) -> RosGraph:
        """Start spinning in a daemon thread (idempotent)."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._spin, name="ros-graph", daemon=True)
            self._thread.start()
        return self

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except Exception:
            if self.context.ok():
                raise

    def close(self) -> None:
        """Join the spin thread, shut the executor down, destroy the nodes and the context."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self.executor.shutdown(timeout_sec=2.0)
        for node in self.nodes:
            try:
                node.destroy_node()
            except Exception:
                pass
        self.nodes.clear()
        self.context.try_shutdown()
        self._retrieve_teardown_errors()

    def _retrieve_teardown_errors(self) -> None:
        """Fetch the errors of callbacks that ran into an entity already destroyed during the
        teardown (``InvalidHandle``, rclpy issues #1142/#1491): unfetched, each prints "The
        following exception was never retrieved" when collected. Any other error is printed."""
        from rclpy.exceptions import InvalidHandle

        for task in list(getattr(self.executor, "_futures", ())):
            exc = task.exception() if task.done() else None
            if exc is not None and not isinstance(exc, InvalidHandle):
                print(f"callback error during the graph teardown: {exc!r}", file=sys.stderr)

    def __enter__(self) -> RosGraph:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()


def advertised(node: Node, name: str, namespace: str = "/") -> set[str]:
    """Topics the node ``namespace``/``name`` advertises (graph API), as ``node`` sees them."""
    try:
        return {t for t, _ in node.get_publisher_names_and_types_by_node(name, namespace)}
    except Exception:  # the node is not (yet, or no longer) in the graph
        return set()

