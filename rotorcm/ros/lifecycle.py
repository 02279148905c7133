"""Drive managed (lifecycle) nodes through their services, as ``ros2 lifecycle`` does.

:class:`LifecycleClient` calls ``<node>/change_state`` and ``<node>/get_state``
(``lifecycle_msgs``) from a plain rclpy node that someone spins; :func:`bring_up` walks a
list of managed nodes to a target state one after the other (configure, then activate),
the order in which an industrial system brings its nodes up.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node

from rotorcm.errors import RotorcmError

__all__ = ["STEPS", "LifecycleClient", "LifecycleError", "bring_up"]

#: transitions from unconfigured up to each target state
STEPS = {"unconfigured": (), "inactive": ("configure",), "active": ("configure", "activate")}


class LifecycleError(RotorcmError):
    """A managed node is unreachable, does not answer, or refused a transition."""


class LifecycleClient:
    """Drives a managed node through its lifecycle services, as ``ros2 lifecycle`` does.

    Parameters
    ----------
    node : Node
        A plain helper node (spun by the graph) that owns the clients.
    target : str
        Fully qualified name of the managed node, e.g. ``/rotor_sim_node``.
    timeout_s : float
        Wall time (s) to wait for a service and for each answer.

    Raises
    ------
    LifecycleError
        The services do not appear within ``timeout_s``.
    """

    def __init__(self, node: Node, target: str, timeout_s: float = 30.0) -> None:
        self.timeout_s = timeout_s
        self._change = node.create_client(ChangeState, f"{target}/change_state")
        self._get = node.create_client(GetState, f"{target}/get_state")
        for client in (self._change, self._get):
            if not client.wait_for_service(timeout_sec=timeout_s):
                msg = f"lifecycle service {client.srv_name} not available"
                raise LifecycleError(msg)

    def _call(self, client, request):
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        if not done.wait(self.timeout_s):
            msg = f"no answer from {client.srv_name}"
            raise LifecycleError(msg)
        return future.result()

    def state(self) -> str:
        """Label of the current state (``unconfigured``, ``inactive``, ``active``, ...)."""
        return self._call(self._get, GetState.Request()).current_state.label

    def change(self, transition: str) -> bool:
        """Request ``configure``, ``activate``, ``deactivate``, ``cleanup`` or ``shutdown``
        (``shutdown`` from the current primary state); True when the transition succeeded."""
        ids = {"configure": Transition.TRANSITION_CONFIGURE,
               "activate": Transition.TRANSITION_ACTIVATE,
               "deactivate": Transition.TRANSITION_DEACTIVATE,
               "cleanup": Transition.TRANSITION_CLEANUP,
               "shutdown": {"unconfigured": Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
                            "inactive": Transition.TRANSITION_INACTIVE_SHUTDOWN,
                            "active": Transition.TRANSITION_ACTIVE_SHUTDOWN}}
        tid = ids[transition]
        if isinstance(tid, dict):
            tid = tid[self.state()]
        request = ChangeState.Request()
        request.transition.id = tid
        return bool(self._call(self._change, request).success)


def bring_up(node: Node, targets: Iterable[str], *, state: str = "active",
             timeout_s: float = 30.0, say: Callable[[str], object] = print) -> None:
    """Take each managed node of ``targets`` (fully qualified names) to ``state``, in order:
    a node is configured and activated before the next one is touched.

    Parameters
    ----------
    node : Node
        A plain node, spun by someone else, for the service clients.
    targets : iterable of str
        Fully qualified node names, e.g. ``/m1/rotor_sim_node``.
    state : str
        ``unconfigured`` (nothing), ``inactive`` (configure) or ``active``.
    timeout_s : float
        Wall time (s) for each service to appear and each answer.
    say : callable(str)
        Progress lines.

    Raises
    ------
    LifecycleError
        A node's services did not appear, or a transition failed (named).
    """
    steps = STEPS[state]
    for target in targets:
        client = LifecycleClient(node, target, timeout_s=timeout_s)
        for step in steps:
            if not client.change(step):
                msg = f"{target}: transition {step} failed (state {client.state()}; see its log)"
                raise LifecycleError(msg)
        say(f"{target}: {client.state()}")
