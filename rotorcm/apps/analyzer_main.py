"""The ``fault_analyzer_node`` executable: the analyzer node with the simulator as the forward
model of its fault-size fits (issue 16; README "Live fault size").

The analyzer package may not import the simulator (tests/test_layers.py), so this
application-layer module builds the node with a
:class:`~fault_analyzer_node.fit_worker.ForwardModel` made of :func:`fit_job` (sizes the
hypotheses of one window with :func:`rotorcm.apps.fit.fit_diagnosis`, ranked by
confidence x fit weight) and :func:`load_machine` (a ``rotorcm calibrate`` machine file,
:func:`rotorcm.apps.calibrate.read_machine_file`). The fits run in a separate process
(:attr:`~fault_analyzer_node.fit_worker.WorkerMode.PROCESS`): the simulator's numba
kernels hold the GIL for seconds.

Kept free of rclpy at import: the fit worker process imports this module to unpickle
:func:`fit_job`; the node is imported by :func:`main` only.
"""

from __future__ import annotations

import sys

from fault_analyzer_node.fit_worker import (
    FitAnswer,
    FitJob,
    FittedFault,
    ForwardModel,
    WorkerMode,
)
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.params import SimParams
from rotorcm.apps.calibrate import read_machine_file
from rotorcm.apps.fit import FitOutcome, balance_quality, fit_diagnosis, ranked
from rotorcm.errors import ParameterError

__all__ = ["SIMULATOR", "fit_job", "fitted_fault", "load_machine", "main", "warm_up"]


def load_machine(path: str) -> SimParams:
    """The healthy machine of a ``rotorcm calibrate`` machine file.

    Raises
    ------
    ParameterError
        Unreadable file, another format version or invalid parameters (the reason).
    """
    return read_machine_file(path)


def fitted_fault(o: FitOutcome, diagnosis) -> FittedFault:
    """The plain-data form of one :class:`~rotorcm.apps.fit.FitOutcome` (the ISO 21940
    balance quality attached to an unbalance)."""
    h = o.hypothesis
    balance = balance_quality(o, diagnosis) if h.type.value == "unbalance" else None
    if o.size is None:
        return FittedFault(type=h.type.value, confidence=float(h.confidence), note=o.reason,
                           balance=balance)
    size = o.size_dict()  # a spall's width with its arc length and depth
    return FittedFault(type=h.type.value, confidence=float(h.confidence), size=size,
                       misfit=float(o.size.misfit), weight=float(o.weight), balance=balance)


def fit_job(job: FitJob) -> FitAnswer:
    """Fit the job's most confident hypotheses with the simulator of ``job.machine``.

    Raises
    ------
    ParameterError
        ``job.machine`` is not a :class:`~rotor_sim_node.params.SimParams`.
    """
    if not isinstance(job.machine, SimParams):
        raise ParameterError("machine", type(job.machine).__name__, "SimParams")
    d = job.diagnosis
    outcomes, notes = fit_diagnosis(d, job.blocks, {}, max_fitted=job.max_fitted,
                                    machine=job.machine)
    by_id = {id(o.hypothesis): o for o in outcomes}
    order = [h for h in ranked(d.faults, outcomes) if id(h) in by_id]
    return FitAnswer(faults=tuple(fitted_fault(by_id[id(h)], d) for h in order),
                     notes=tuple(notes))


def warm_up() -> None:
    """Load the simulator's compiled kernels in a fresh worker process (a 0.1 s run of the
    healthy JIS 6306 machine at 5 kHz), so the first live fit does not pay for it."""
    simulate(SimParams.from_preset("jis6306"), 0.1, 5000.0, 0.0)


#: the simulator as the analyzer's forward model (fits in a worker process)
SIMULATOR = ForwardModel(fit=fit_job, load_machine=load_machine, mode=WorkerMode.PROCESS,
                         name="rotor simulator (rotor_sim_node.ball_rotor)", warm_up=warm_up)


def main(args: list[str] | None = None) -> int:
    """Entry point of the ``fault_analyzer_node`` console script (accepts ``--ros-args``;
    ``--managed`` starts the lifecycle node)."""
    from fault_analyzer_node.node import main as node_main

    return node_main(args, forward_model=SIMULATOR)


if __name__ == "__main__":
    sys.exit(main())
