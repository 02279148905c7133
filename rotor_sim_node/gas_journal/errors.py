"""Errors of the gas journal bearing model.

Both subclass :class:`rotor_sim_node.chunk.SimulationError` (hence
:class:`rotorcm.errors.RotorcmError`), so the node and the CLI treat a failed gas-bearing
chunk like a failed ball-bearing chunk.
"""

from __future__ import annotations

from rotor_sim_node.chunk import SimulationError

__all__ = ["FilmSolverError", "RubError"]


class FilmSolverError(SimulationError):
    """The film solve failed (no convergence within the sweep limit, or a non-finite value).

    Attributes
    ----------
    sweeps : int
        Sweeps used before giving up.
    """

    def __init__(self, what: str, sweeps: int) -> None:
        msg = f"film solver: {what} after {sweeps} sweeps"
        super().__init__(msg)
        self.sweeps = sweeps


class RubError(SimulationError):
    """The minimum film thickness reached the rub limit: journal and sleeve touch.

    Attributes
    ----------
    time_s : float
        Simulated time of the rejected state (s).
    min_film_ratio : float
        Minimum H = h/C_r of the rejected state (-).
    limit : float
        The rub limit ``rub_film_ratio`` (-).
    """

    def __init__(self, time_s: float, min_film_ratio: float, limit: float) -> None:
        msg = (f"rub at t = {time_s:.6g} s: minimum film h/C_r = {min_film_ratio:.4g} "
               f"<= rub_film_ratio = {limit:g}; the gas film cannot carry this state")
        super().__init__(msg)
        self.time_s, self.min_film_ratio, self.limit = time_s, min_film_ratio, limit
