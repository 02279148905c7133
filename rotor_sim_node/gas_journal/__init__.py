"""Gas journal bearing rotor on an elastomer suspension (docs/model.md §6, seed 000); no rclpy.

Public API: :class:`GasJournalParams` (validated SI parameters), :class:`FilmSolver`
(compressible Reynolds film, steady and implicit transient), :class:`GasJournalModel`
(streaming simulator behind the simulator interface), :func:`static_equilibrium`, and the
Poincaré / growth-rate sweeps of :mod:`.bifurcation`. See ``docs/gas_bearing.md``.
"""

from rotor_sim_node.gas_journal.bifurcation import (
    Motion,
    SweepPoint,
    classify_section,
    periodicity_threshold,
    poincare_run,
    sweep,
    whirl_growth_rate,
)
from rotor_sim_node.gas_journal.errors import FilmSolverError, RubError
from rotor_sim_node.gas_journal.film import FilmSolution, FilmSolver
from rotor_sim_node.gas_journal.model import (
    CHANNEL_NAMES,
    Equilibrium,
    GasJournalModel,
    static_equilibrium,
)
from rotor_sim_node.gas_journal.params import (
    GasJournalParams,
    TimeScheme,
    UnbalanceConvention,
    bearing_number,
    param_specs,
)

__all__ = [
    "CHANNEL_NAMES",
    "Equilibrium",
    "FilmSolution",
    "FilmSolver",
    "FilmSolverError",
    "GasJournalModel",
    "GasJournalParams",
    "Motion",
    "RubError",
    "SweepPoint",
    "TimeScheme",
    "UnbalanceConvention",
    "bearing_number",
    "classify_section",
    "param_specs",
    "periodicity_threshold",
    "poincare_run",
    "static_equilibrium",
    "sweep",
    "whirl_growth_rate",
]
