"""Baseline bags for the analyzer node: where they may come from, and loading off the
parameter callback (no rclpy).

:func:`resolve_baseline_path` confines a run-time ``baseline_bag`` to ``baseline_dir``
(symlinks and ``..`` resolved first); its errors never name any other path nor depend on
whether something outside exists, so the parameter cannot serve as a file-existence or
file-type oracle ("/etc/shadow is not an MCAP file"). :class:`BaselineLoader` runs the
loads in one background thread, the latest request winning, so a 500 MB bag cannot block
the executor; results and failures go to callbacks.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rotorcm.errors import ParameterError, RotorcmError

__all__ = ["BaselineLoader", "LoaderState", "resolve_baseline_path"]

_ALLOWED = "a bag directory or .mcap file under baseline_dir"


def resolve_baseline_path(value: str, baseline_dir: str) -> Path:
    """The real path of a run-time ``baseline_bag`` value, confined to ``baseline_dir``.

    A relative ``value`` is taken relative to ``baseline_dir``. The path is resolved
    (symlinks, ``..``) before the containment check; only a path inside is looked at, and
    it must look like a bag (a directory with ``metadata.yaml`` or ``.mcap`` files, or a
    ``.mcap`` file). Every refusal has the same text, so the reply tells nothing about
    what exists anywhere.

    Parameters
    ----------
    value : str
        The requested ``baseline_bag``.
    baseline_dir : str
        The configured directory; empty disables run-time baselines.

    Returns
    -------
    Path
        Resolved path inside ``baseline_dir``.

    Raises
    ------
    ParameterError
        Run-time baselines disabled, or the path is not a bag inside ``baseline_dir``.
    """
    if not baseline_dir:
        raise ParameterError("baseline_bag", value, "nothing at run time: baseline_dir is "
                             "empty, so run-time baselines are disabled (docs/security.md)")
    root = Path(os.path.realpath(baseline_dir))
    raw = Path(value)
    real = Path(os.path.realpath(raw if raw.is_absolute() else root / raw))
    if root not in real.parents or not _looks_like_bag(real):
        raise ParameterError("baseline_bag", value, _ALLOWED)
    return real


def _looks_like_bag(path: Path) -> bool:
    if path.is_dir():
        return (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))
    return path.is_file() and path.suffix == ".mcap"


@dataclass(frozen=True, slots=True)
class LoaderState:
    """Last outcome of a :class:`BaselineLoader`: ``idle``, ``loading``, ``loaded`` or
    ``failed``, with the request key and a message (the error text when failed)."""

    state: str
    key: Any = None
    message: str = ""


class BaselineLoader:
    """One worker thread loading baselines; a newer request supersedes a pending one.

    Parameters
    ----------
    on_loaded : callable(key, baseline)
        Called in the worker with the result of the latest request.
    on_failed : callable(key, error)
        Called in the worker when the latest request raised (any exception: the worker
        never dies).
    """

    def __init__(self, *, on_loaded: Callable[[Any, Any], None],
                 on_failed: Callable[[Any, Exception], None]) -> None:
        self._on_loaded, self._on_failed = on_loaded, on_failed
        self._cond = threading.Condition()
        self._request: tuple[int, Any, Callable[[], Any]] | None = None
        self._generation = 0
        self._busy = False
        self._closed = False
        self.state = LoaderState("idle")
        self._thread = threading.Thread(target=self._run, daemon=True, name="baseline-loader")
        self._thread.start()

    def submit(self, key: Any, load: Callable[[], Any]) -> int:
        """Queue ``load()`` for ``key``; returns its generation (later ones supersede it)."""
        with self._cond:
            self._generation += 1
            self._request = (self._generation, key, load)
            self.state = LoaderState("loading", key)
            self._cond.notify_all()
            return self._generation

    def cancel(self) -> None:
        """Drop a pending request and discard the result of a running one."""
        with self._cond:
            self._generation += 1
            self._request = None
            self.state = LoaderState("idle")
            self._cond.notify_all()

    def wait_idle(self, timeout_s: float) -> bool:
        """Wait until no request is pending or running (for tests and shutdown)."""
        with self._cond:
            return self._cond.wait_for(lambda: self._request is None and not self._busy,
                                       timeout_s)

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the worker (a running load finishes in the background, its result dropped)."""
        with self._cond:
            self._closed = True
            self._generation += 1
            self._request = None
            self._cond.notify_all()
        self._thread.join(timeout=timeout_s)

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._closed or self._request is not None)
                if self._closed:
                    return
                gen, key, load = self._request  # type: ignore[misc]
                self._request, self._busy = None, True
            try:
                result, error = load(), None
            except Exception as exc:  # a worker thread must never die
                result, error = None, exc
            with self._cond:
                current = gen == self._generation and not self._closed
                if current:
                    self.state = (LoaderState("loaded", key) if error is None else
                                  LoaderState("failed", key, _text(error)))
            if current:
                try:
                    if error is None:
                        self._on_loaded(key, result)
                    else:
                        self._on_failed(key, error)
                except Exception as exc:  # a callback error must not kill the worker
                    with self._cond:
                        self.state = LoaderState("failed", key, f"callback: {_text(exc)}")
            with self._cond:
                self._busy = False
                self._cond.notify_all()


def _text(exc: Exception) -> str:
    return str(exc) if isinstance(exc, RotorcmError) else f"{type(exc).__name__}: {exc}"
