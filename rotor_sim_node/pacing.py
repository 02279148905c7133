"""Real-time pacing of the simulated stream (no rclpy; the clock is injected).

The simulator publishes chunks of ``chunk_s`` of simulated time. At ``real_time_factor``
``r > 0`` the stream time ``t_sim`` may run at most to the target

    t_target = t_sim,0 + (t_wall − t_wall,0) · r

where ``(t_wall,0, t_sim,0)`` is the *pace origin*: set when the factor changes
(:meth:`Pacer.repace`), and once more after the first chunk (:meth:`Pacer.produced`), which
includes numba's compilation and must not count as a stall. ``r = 0`` runs as fast as
possible. A node timer calls :meth:`Pacer.burst` every ``min(chunk_s, 20 ms)``; one burst
produces the chunks that are due within :data:`BURST_S` of wall time, so a stalled node
catches up in bursts with contiguous samples (never skipping any) instead of blocking its
executor. When a whole burst is used up and the achieved factor since the pace origin stays
below :data:`LAG_RATIO` · ``r`` for :data:`LAG_AFTER_S`, the burst returns a warning text,
at most every :data:`LAG_EVERY_S`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from rotorcm.clock import Clock
from rotorcm.validation import check_range

__all__ = ["BURST_S", "LAG_AFTER_S", "LAG_EVERY_S", "LAG_RATIO", "RTF_RANGE", "Pacer"]

#: wall time one timer callback may spend producing chunks (s)
BURST_S = 0.05
#: wall time after a pace origin before a lag is judged (s)
LAG_AFTER_S = 2.0
#: least wall time between two lag warnings (s)
LAG_EVERY_S = 5.0
#: achieved / requested real-time factor below which the node is lagging (–)
LAG_RATIO = 0.9
#: accepted real-time factors (–; 0 = as fast as possible), as the node parameter
RTF_RANGE = (0.0, 1000.0)
#: slack of the due test (s): a chunk that ends exactly at the target is due
_EPS_S = 1e-9


class Pacer:
    """When the next chunk is due, and whether the stream keeps its real-time factor.

    Parameters
    ----------
    real_time_factor : float
        Simulated seconds per wall second (–); 0 = as fast as possible.
    sim_time_s : float
        Stream time at the start (s): the first pace origin.
    clock : Clock
        Monotonic wall clock (s), :func:`time.monotonic` by default.

    Raises
    ------
    ParameterError
        ``real_time_factor`` outside :data:`RTF_RANGE`.
    """

    def __init__(self, real_time_factor: float, *, sim_time_s: float = 0.0,
                 clock: Clock = time.monotonic) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._rtf = check_range("real_time_factor", real_time_factor, *RTF_RANGE)
        self._wall0_s = clock()
        self._sim0_s = float(sim_time_s)
        self._last_lag_s = -float("inf")
        self._warm = False

    @property
    def real_time_factor(self) -> float:
        """The current real-time factor (–)."""
        return self._rtf

    def now(self) -> float:
        """The injected clock's reading (s)."""
        return self._clock()

    def repace(self, real_time_factor: float, sim_time_s: float) -> None:
        """Pace from now at ``real_time_factor``, the stream being at ``sim_time_s`` (s).

        Raises
        ------
        ParameterError
            ``real_time_factor`` outside :data:`RTF_RANGE`.
        """
        rtf = check_range("real_time_factor", real_time_factor, *RTF_RANGE)
        with self._lock:
            self._rtf, self._wall0_s, self._sim0_s = rtf, self._clock(), float(sim_time_s)

    def target_s(self) -> float:
        """Stream time the pace allows now (s); ``inf`` at factor 0."""
        with self._lock:
            if self._rtf <= 0:
                return float("inf")
            return self._sim0_s + (self._clock() - self._wall0_s) * self._rtf

    def due(self, sim_time_s: float, chunk_s: float) -> bool:
        """True when a chunk of ``chunk_s`` (s) starting at ``sim_time_s`` (s) may be produced."""
        return sim_time_s + chunk_s <= self.target_s() + _EPS_S

    def produced(self, sim_time_s: float) -> None:
        """A chunk was produced, the stream now at ``sim_time_s`` (s): after the first one
        (numba compilation included) the pace starts afresh."""
        if not self._warm:
            self._warm = True
            self.repace(self._rtf, sim_time_s)

    def achieved(self, sim_time_s: float) -> float | None:
        """Real-time factor achieved since the pace origin (–); None before
        :data:`LAG_AFTER_S` of wall time or at factor 0."""
        with self._lock:
            rtf, wall = self._rtf, self._clock() - self._wall0_s
            sim = sim_time_s - self._sim0_s
        if rtf <= 0 or wall < LAG_AFTER_S:
            return None
        return sim / wall

    def lag_warning(self, sim_time_s: float) -> str | None:
        """The warning to log when the stream falls behind its factor (None otherwise, and
        within :data:`LAG_EVERY_S` of the previous warning)."""
        achieved = self.achieved(sim_time_s)
        rtf = self._rtf
        if achieved is None or achieved >= LAG_RATIO * rtf:
            return None
        now = self._clock()
        with self._lock:
            if now - self._last_lag_s <= LAG_EVERY_S:
                return None
            self._last_lag_s = now
        return (f"cannot keep real_time_factor {rtf:g}: achieved {achieved:.2f} "
                "(samples stay contiguous)")

    def burst(self, sim_time_s: Callable[[], float], chunk_s: float,
              produce: Callable[[], bool]) -> str | None:
        """Produce the due chunks for up to :data:`BURST_S` of wall time.

        Parameters
        ----------
        sim_time_s : callable() -> float
            The stream time of the next sample (s).
        chunk_s : float
            Simulated duration of one chunk (s).
        produce : callable() -> bool
            Produces and publishes one chunk; False = stop the burst (the node is no
            longer active).

        Returns
        -------
        str or None
            The lag warning when the whole burst was used up (:meth:`lag_warning`), else None.
        """
        deadline = self._clock() + BURST_S
        while self._clock() < deadline:
            if not self.due(sim_time_s(), chunk_s):
                return None
            if not produce():
                return None
            self.produced(sim_time_s())
        return self.lag_warning(sim_time_s())
