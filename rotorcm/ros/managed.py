"""The lifecycle transitions of a managed node, shared by the simulator and the analyzer.

A node shell provides four steps, ``_configure`` (validate and allocate; raises
:class:`~rotorcm.errors.RotorcmError` for a refused parameter set), ``_activate``,
``_deactivate`` and ``_cleanup``. :class:`ManagedTransitions`, the first base (before the
shell, whose plain ``_drop`` it replaces, and :class:`rclpy.lifecycle.LifecycleNode`), maps
the standard transitions onto them: a refused configure is logged, cleaned up and FAILURE
(the node stays unconfigured); activate enables the lifecycle publishers before the step
starts publishing; deactivate runs the step (nothing more in flight) before the publishers
are disabled; cleanup, shutdown and error free everything.
"""

from __future__ import annotations

from rclpy.lifecycle import LifecycleState, TransitionCallbackReturn

from rotorcm.errors import RotorcmError


class ManagedTransitions:
    """Lifecycle callbacks around the shell's ``_configure/_activate/_deactivate/_cleanup``
    (module docstring); the first base of a managed node."""

    def _drop(self, pub) -> None:
        """Destroy a lifecycle publisher (the shell's plain ``_drop`` destroys a plain one)."""
        self.destroy_lifecycle_publisher(pub)  # type: ignore[attr-defined]

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self._configure()
        except RotorcmError as exc:
            self.get_logger().error(f"configure failed: {exc}")  # type: ignore[attr-defined]
            self._cleanup()
            return TransitionCallbackReturn.FAILURE
        return super().on_configure(state)  # type: ignore[misc]

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        ret = super().on_activate(state)  # type: ignore[misc]  # publishers first
        self._activate()
        return ret

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._deactivate()  # nothing in flight before the publishers are disabled
        return super().on_deactivate(state)  # type: ignore[misc]

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._cleanup()
        return super().on_cleanup(state)  # type: ignore[misc]

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._cleanup()
        return super().on_shutdown(state)  # type: ignore[misc]

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._cleanup()
        return TransitionCallbackReturn.SUCCESS
