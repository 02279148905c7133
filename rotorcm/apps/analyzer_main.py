"""The ``fault_analyzer_node`` executable: the analyzer node with the simulator as the forward
model of its fault-size fits (issue 16; README "Live fault size").

The analyzer package may not import the simulator (tests/test_layers.py), so this
application-layer module builds the node with a
:class:`~fault_analyzer_node.fit_worker.ForwardModel` made of :func:`fit_job` (sizes the
hypotheses of one window with :func:`rotorcm.apps.fit.fit_diagnosis`, ranked by
confidence x fit weight) and :func:`load_machine` (a ``rotorcm calibrate`` machine file as
a :class:`MachineModel`: :func:`rotorcm.apps.calibrate.read_machine_file` and its
``[channels]`` map, :func:`~rotorcm.apps.calibrate.read_machine_channels`, applied to the
fitted window's records by :func:`fit_records` as ``rotorcm analyze --fit --machine`` does).
The fits run in a separate process
(:attr:`~fault_analyzer_node.fit_worker.WorkerMode.PROCESS`): the simulator's numba
kernels hold the GIL for seconds.

Kept free of rclpy at import: the fit worker process imports this module to unpickle
:func:`fit_job`; the node is imported by :func:`main` only.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from dataclasses import dataclass, field

from fault_analyzer_node.fit_worker import (
    FitAnswer,
    FitJob,
    FittedFault,
    ForwardModel,
    WorkerMode,
)
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.params import SimParams
from rotorcm.apps.calibrate import apply_channel_map, read_machine_channels, read_machine_file
from rotorcm.apps.fit import FitOutcome, balance_quality, fit_diagnosis, ranked
from rotorcm.errors import ParameterError
from rotorcm.signals import VibrationBlock

__all__ = ["SIMULATOR", "MachineModel", "fit_job", "fit_records", "fitted_fault",
           "load_machine", "main", "warm_up"]


@dataclass(frozen=True, slots=True)
class MachineModel:
    """A machine file as the live fit uses it (plain data: it crosses to the fit process).

    Attributes
    ----------
    params : SimParams
        The healthy machine (faults and noise zero).
    channels : dict
        The file's ``[channels]`` map, record channel name → simulator channel name (empty
        when the file has none): a measured machine's probe names as the simulator's.
    """

    params: SimParams
    channels: dict[str, str] = field(default_factory=dict)


def load_machine(path: str) -> MachineModel:
    """The machine model of a ``rotorcm calibrate`` machine file, checked when the
    ``machine_file`` parameter is set (a refusal rejects the parameter set).

    Raises
    ------
    ParameterError
        Unreadable file, another format version, invalid parameters, or a ``[channels]``
        map that is not a table of strings or whose targets are not simulator channels
        (the message lists them).
    """
    return MachineModel(params=read_machine_file(path), channels=read_machine_channels(path))


def fit_records(blocks: Iterable[VibrationBlock], machine: MachineModel) -> list[VibrationBlock]:
    """The window's records as the fit sees them: channels renamed by the machine's
    ``[channels]`` map (:func:`rotorcm.apps.calibrate.apply_channel_map`, not strict: a
    source a record does not have is ignored, as ``rotorcm analyze --fit --machine``).

    Raises
    ------
    ParameterError
        The map would give a record two channels of one name.
    """
    return [apply_channel_map(b, machine.channels, strict=False) for b in blocks]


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
    """Fit the job's most confident hypotheses with the simulator of ``job.machine``, on
    the window's records renamed by its channel map (:func:`fit_records`; a map that
    would give a record one name twice is the answer's note).

    Raises
    ------
    ParameterError
        ``job.machine`` is not a :class:`MachineModel` (:func:`load_machine`).
    """
    if not isinstance(job.machine, MachineModel):
        raise ParameterError("machine", type(job.machine).__name__,
                             "MachineModel (rotorcm.apps.analyzer_main.load_machine)")
    try:
        blocks = fit_records(job.blocks, job.machine)
    except ParameterError as exc:
        return FitAnswer(notes=(f"fit skipped: machine file [channels]: {exc}",))
    d = job.diagnosis
    outcomes, notes = fit_diagnosis(d, blocks, {}, max_fitted=job.max_fitted,
                                    machine=job.machine.params)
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
