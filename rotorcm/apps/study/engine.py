"""Execution of grouped point evaluations serially or on Dask distributed.

The engine knows nothing about rotors: it runs *groups* of points, each group in one task,
calling ``evaluate(point, carry) -> (result, carry)`` point after point so a group can
continue from its previous point's final state. Groups are the unit of scheduling, retry
and output: a task's results reach ``on_group`` all together, in point order.

Executors (:class:`ExecutorOptions`):

- serial: the groups in this process, in order;
- an embedded :class:`distributed.LocalCluster` (default): ``workers`` processes (default one
  per core), one thread each, closed at the end — nothing to start by hand;
- an existing cluster: ``scheduler="tcp://host:8786"`` (``dask scheduler`` + ``dask worker``,
  or a dask-jobqueue cluster on HPC, see ``docs/studies.md``).

A worker that dies takes its task with it; the scheduler reschedules the task on another
worker (and the nanny of a local cluster restarts the process), so every group is delivered
exactly once. A task that raises is retried ``retries`` times, then the run fails.
``warmup`` runs once on every worker when it starts (the numba kernels are loaded or compiled
once per worker process, not per task).
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from rotorcm.errors import RotorcmError
from rotorcm.validation import check_int, check_range

__all__ = ["EngineError", "ExecutorOptions", "RunStats", "run_groups", "run_points"]

Evaluate = Callable[[Any, Any], tuple[Any, Any]]


class EngineError(RotorcmError):
    """The cluster could not be reached or a task kept failing."""


@dataclass(frozen=True)
class ExecutorOptions:
    """Where the groups run.

    Attributes
    ----------
    serial : bool
        Run in this process (no Dask).
    scheduler : str or None
        Address of an existing Dask scheduler (``tcp://host:port``); None starts a local
        cluster.
    workers : int or None
        Worker processes of the local cluster (default: the number of cores).
    retries : int
        Extra attempts of a task that raised.
    connect_timeout_s : float
        Time allowed to reach an existing scheduler (s).
    """

    serial: bool = False
    scheduler: str | None = None
    workers: int | None = None
    retries: int = 2
    connect_timeout_s: float = 20.0

    def __post_init__(self) -> None:
        if self.workers is not None:
            check_int("workers", self.workers, 1, 4096)
        check_int("retries", self.retries, 0, 100)
        check_range("connect_timeout_s", self.connect_timeout_s, 0.0, 3600.0, lo_open=True)
        if self.serial and self.scheduler:
            from rotorcm.errors import ParameterError

            raise ParameterError("scheduler", self.scheduler, "unset with serial execution")

    @property
    def n_workers(self) -> int:
        """Worker processes of the local cluster."""
        return self.workers or os.cpu_count() or 1


@dataclass(frozen=True)
class RunStats:
    """What a run did.

    Attributes
    ----------
    groups : int
        Groups computed in this run.
    points : int
        Points computed in this run.
    elapsed_s : float
        Wall time from submission to the last result (s), excluding cluster start-up.
    startup_s : float
        Cluster start-up and worker warm-up (s).
    workers : int
        Workers used (1 for serial).
    executor : str
        ``serial``, ``local`` or the scheduler address.
    """

    groups: int
    points: int
    elapsed_s: float
    startup_s: float
    workers: int
    executor: str

    @property
    def points_per_min(self) -> float:
        """Throughput (points/min) over ``elapsed_s``."""
        return 60.0 * self.points / self.elapsed_s if self.elapsed_s > 0 else float("nan")


def run_group(evaluate: Evaluate, points: Sequence[Any]) -> list[Any]:
    """Evaluate ``points`` in order, handing each point's carry to the next."""
    out = []
    carry = None
    for p in points:
        res, carry = evaluate(p, carry)
        out.append(res)
    return out


class _Warmup(WorkerPlugin):
    """Dask worker plugin running ``fn()`` once when a worker (re)starts.

    With ``ignore_sigint`` (embedded local cluster) the worker process ignores SIGINT: a
    Ctrl-C in the terminal reaches the whole process group, and the client, not each
    worker, shuts the local cluster down.
    """

    name = "rotorcm-warmup"

    def __init__(self, fn: Callable[[], Any], *, ignore_sigint: bool = False) -> None:
        self.fn = fn
        self.ignore_sigint = ignore_sigint

    def setup(self, worker: Any) -> None:
        if self.ignore_sigint and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            self.fn()
        except Exception as exc:
            logging.getLogger("rotorcm.study").warning("worker warm-up failed: %s", exc)


def run_groups(
    groups: Sequence[Sequence[Any]],
    evaluate: Evaluate,
    *,
    ids: Sequence[int] | None = None,
    options: ExecutorOptions | None = None,
    on_group: Callable[[int, list[Any]], None] | None = None,
    on_start: Callable[[Any], None] | None = None,
    warmup: Callable[[], Any] | None = None,
    key_prefix: str = "rotorcm-group",
) -> RunStats:
    """Run every group once; deliver each group's results to ``on_group(group_id, results)``.

    Parameters
    ----------
    groups : sequence of sequences
        Points of each group (picklable), evaluated in order within a group.
    evaluate : callable
        ``evaluate(point, carry) -> (result, carry)``; ``carry`` is None at a group's first
        point. Must be picklable (a module-level function or a ``functools.partial``).
    ids : sequence of int, optional
        Group ids passed to ``on_group`` (default 0, 1, ...).
    options : ExecutorOptions, optional
        Executor (default: local cluster, one worker per core).
    on_group : callable, optional
        Called in this process, in completion order, once per group.
    on_start : callable, optional
        Called with the Dask client once the cluster is up (None when serial).
    warmup : callable, optional
        Run once per worker at start (and once here before a local cluster starts, so the
        workers find the numba cache filled).
    key_prefix : str
        Prefix of the Dask task keys (``<prefix>-<group id>``).

    Returns
    -------
    RunStats

    Raises
    ------
    EngineError
        Scheduler unreachable, or a task failed after its retries.
    """
    opts = options or ExecutorOptions()
    gids = list(range(len(groups))) if ids is None else [int(i) for i in ids]
    if len(gids) != len(groups):
        msg = f"{len(gids)} ids for {len(groups)} groups"
        raise EngineError(msg)
    deliver = on_group or (lambda gid, res: None)
    n_points = sum(len(g) for g in groups)
    t_start = time.perf_counter()
    if not groups:  # nothing to do: no cluster
        if on_start is not None:
            on_start(None)
        return RunStats(0, 0, 0.0, 0.0, 0, "none")
    if opts.serial:
        if warmup is not None:
            warmup()
        if on_start is not None:
            on_start(None)
        t0 = time.perf_counter()
        for gid, g in zip(gids, groups, strict=True):
            deliver(gid, run_group(evaluate, g))
        return RunStats(len(groups), n_points, time.perf_counter() - t0, t0 - t_start, 1,
                        "serial")
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if opts.scheduler is None and warmup is not None:
        warmup()
    try:
        if opts.scheduler is None:
            cluster = LocalCluster(n_workers=opts.n_workers, threads_per_worker=1,
                                   processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0",
                                   silence_logs=logging.ERROR)
            client = Client(cluster)
            executor = "local"
        else:
            try:
                client = Client(opts.scheduler, timeout=f"{opts.connect_timeout_s}s")
            except (OSError, TimeoutError) as exc:
                msg = f"cannot reach the Dask scheduler at {opts.scheduler}: {exc}"
                raise EngineError(msg) from None
            executor = opts.scheduler
    except EngineError:
        raise
    except Exception as exc:  # distributed raises plain Exceptions on start-up problems
        if cluster is not None:
            cluster.close()
        msg = f"could not start the Dask cluster: {exc}"
        raise EngineError(msg) from exc
    try:
        if warmup is not None:
            client.register_plugin(_Warmup(warmup, ignore_sigint=cluster is not None))
        n_workers = len(client.scheduler_info(n_workers=-1)["workers"]) or opts.n_workers
        if on_start is not None:
            on_start(client)
        t0 = time.perf_counter()
        futures = {}
        for gid, g in zip(gids, groups, strict=True):
            fut = client.submit(run_group, evaluate, list(g), key=f"{key_prefix}-{gid}",
                                retries=opts.retries, pure=False)
            futures[fut.key] = (gid, fut)
        for fut in as_completed([f for _, f in futures.values()]):
            gid, _ = futures.pop(fut.key)
            try:
                res = fut.result()
            except Exception as exc:
                msg = f"task {gid} failed after {opts.retries} retries: {type(exc).__name__}: " \
                      f"{exc}"
                raise EngineError(msg) from exc
            fut.release()
            deliver(gid, res)
        return RunStats(len(groups), n_points, time.perf_counter() - t0, t0 - t_start,
                        n_workers, executor)
    finally:
        try:
            client.close()
        finally:
            if cluster is not None:
                cluster.close()


def run_points(
    points: Sequence[Any],
    evaluate: Evaluate,
    *,
    points_per_group: int = 1,
    options: ExecutorOptions | None = None,
    warmup: Callable[[], Any] | None = None,
    progress: bool = False,
) -> list[Any]:
    """Evaluate ``points`` on the study engine and return the results in point order.

    Consecutive runs of ``points_per_group`` points form one task; inside a task each point
    receives the previous point's carry (continuation), so the grouping — not the number of
    workers — determines the numbers.

    Parameters
    ----------
    points : sequence
        Picklable point descriptions (e.g. dicts of parameter values).
    evaluate : callable
        ``evaluate(point, carry) -> (result, carry)``; ``carry`` is None at a task's first
        point.
    points_per_group : int
        Points per task (≥ 1).
    options : ExecutorOptions, optional
        Serial, local cluster (default) or an existing scheduler.
    warmup : callable, optional
        Run once per worker process.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    list
        ``evaluate``'s results, one per point, in the order of ``points``.

    Examples
    --------
    >>> def square(x, carry):
    ...     return x * x, None
    >>> run_points([1, 2, 3], square, options=ExecutorOptions(serial=True))
    [1, 4, 9]
    """
    per = check_int("points_per_group", points_per_group, 1)
    groups = [list(points[i:i + per]) for i in range(0, len(points), per)]
    out: list[list[Any] | None] = [None] * len(groups)
    bar = make_progress(len(points), disable=not progress)

    def collect(gid: int, res: list[Any]) -> None:
        out[gid] = res
        bar.update(len(res))

    try:
        run_groups(groups, evaluate, options=options, on_group=collect, warmup=warmup)
    finally:
        bar.close()
    return [r for g in out for r in (g or [])]


def make_progress(total: int, *, initial: int = 0, disable: bool = False, desc: str = "points"
                  ) -> Any:
    """tqdm bar on stderr: points done / total, rate (points/s), elapsed and ETA."""
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="pt", desc=desc, file=sys.stderr,
                disable=disable, smoothing=0.0, dynamic_ncols=True, mininterval=0.5)
