"""rotor_sim_node.gas_journal.errors: gas-film failures are simulation errors with their data."""

from __future__ import annotations

from rotor_sim_node.chunk import SimulationError
from rotor_sim_node.gas_journal.errors import FilmSolverError, RubError


def test_film_solver_error_says_what_and_after_how_many_sweeps():
    err = FilmSolverError("no convergence", 400)
    assert str(err) == "film solver: no convergence after 400 sweeps" and err.sweeps == 400
    assert isinstance(err, SimulationError)


def test_rub_error_carries_time_film_and_limit():
    err = RubError(0.125, 0.0421, 0.05)
    assert (err.time_s, err.min_film_ratio, err.limit) == (0.125, 0.0421, 0.05)
    assert str(err).startswith("rub at t = 0.125 s: minimum film h/C_r = 0.0421 <= "
                               "rub_film_ratio = 0.05")
    assert isinstance(err, SimulationError)
