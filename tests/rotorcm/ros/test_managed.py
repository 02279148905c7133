"""rotorcm.ros.managed: the lifecycle transitions mapped onto a shell's four steps."""

from __future__ import annotations

from rclpy.lifecycle import TransitionCallbackReturn

from rotorcm.errors import ParameterError
from rotorcm.ros.managed import ManagedTransitions

OK = TransitionCallbackReturn.SUCCESS


class _Logger:
    def __init__(self, calls: list[str]) -> None:
        self.calls = calls

    def error(self, text: str) -> None:
        self.calls.append(f"log {text}")


class _Base:
    """Stands in for LifecycleNode: records the base transitions (publishers on/off)."""

    def __init__(self) -> None:
        self.calls: list[str] = []

    def get_logger(self) -> _Logger:
        return _Logger(self.calls)

    def destroy_lifecycle_publisher(self, pub: str) -> None:
        self.calls.append(f"destroy lifecycle {pub}")

    def on_configure(self, state) -> TransitionCallbackReturn:
        self.calls.append("base configure")
        return OK

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.calls.append("publishers on")
        return OK

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.calls.append("publishers off")
        return OK

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self.calls.append("base cleanup")
        return OK

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self.calls.append("base shutdown")
        return OK


class _Shell(_Base):
    refuse = False

    def _configure(self) -> None:
        if self.refuse:
            raise ParameterError("window_s", -1.0, "> 0")
        self.calls.append("configure")

    def _activate(self) -> None:
        self.calls.append("activate")

    def _deactivate(self) -> None:
        self.calls.append("deactivate")

    def _cleanup(self) -> None:
        self.calls.append("cleanup")

    def _drop(self, pub: str) -> None:
        self.calls.append(f"destroy plain {pub}")


class _Managed(ManagedTransitions, _Shell):
    pass


def test_publishers_go_on_before_the_step_and_off_after_it():
    node = _Managed()
    assert node.on_configure(None) is OK
    assert node.on_activate(None) is OK
    assert node.on_deactivate(None) is OK
    assert node.on_cleanup(None) is OK
    assert node.calls == ["configure", "base configure", "publishers on", "activate",
                          "deactivate", "publishers off", "cleanup", "base cleanup"]


def test_a_refused_configure_is_logged_cleaned_up_and_fails():
    node = _Managed()
    node.refuse = True
    assert node.on_configure(None) is TransitionCallbackReturn.FAILURE
    assert node.calls[0].startswith("log configure failed:") and "window_s" in node.calls[0]
    assert node.calls[1:] == ["cleanup"]  # never the base configure


def test_shutdown_and_error_free_everything_and_lifecycle_publishers_are_dropped():
    node = _Managed()
    assert node.on_shutdown(None) is OK and node.on_error(None) is OK
    node._drop("pub")  # the mixin's, not the shell's plain one
    assert node.calls == ["cleanup", "base shutdown", "cleanup", "destroy lifecycle pub"]
