"""Injected clocks for the core objects that keep time (no ROS).

Objects that pace, time out or throttle (``rotor_sim_node.pacing.Pacer``,
``fault_analyzer_node.service.AnalyzerService``) take a :data:`Clock`: a callable returning
monotonic seconds, :func:`time.monotonic` by default. Tests pass a :class:`ManualClock` and
step it, so pacing, STALE and throttling are checked without spinning a ROS graph or
sleeping, as diagnostic_updater's tasks are tested.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from rotorcm.validation import check_finite, check_range

__all__ = ["Clock", "ManualClock"]

#: a monotonic clock: seconds (s) since an arbitrary origin, never decreasing
Clock = Callable[[], float]


class ManualClock:
    """A :data:`Clock` that moves only when told (thread-safe).

    Parameters
    ----------
    start_s : float
        Initial reading (s).

    Examples
    --------
    >>> clock = ManualClock(10.0)
    >>> clock.advance(0.25)
    10.25
    >>> clock()
    10.25
    """

    def __init__(self, start_s: float = 0.0) -> None:
        self._now_s = check_finite("start_s", start_s)
        self._lock = threading.Lock()

    def __call__(self) -> float:
        """The current reading (s)."""
        with self._lock:
            return self._now_s

    def advance(self, dt_s: float) -> float:
        """Move the clock forward by ``dt_s`` (s) and return the new reading (s).

        Raises
        ------
        ParameterError
            ``dt_s`` negative or not finite (a monotonic clock never goes back).
        """
        check_range("dt_s", dt_s, 0.0, float("inf"), hi_open=True)
        with self._lock:
            self._now_s += float(dt_s)
            return self._now_s
