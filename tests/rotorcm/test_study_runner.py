"""Studies on Dask: local cluster = serial, a killed worker loses nothing, resume counts.

All runs use the tiny study of ``test_study_cases`` (12 points, 6 tasks of 2). The cluster
tests share one 2-worker ``LocalCluster`` on loopback, reached through ``--scheduler``
(``ExecutorOptions(scheduler=...)``); the first test uses the embedded default cluster.
"""

from __future__ import annotations

import os
import signal

import pytest
from test_study_cases import tiny_study

from rotorcm.apps.study import (
    ExecutorOptions,
    StudyResultsError,
    read_results,
    run_points,
    run_study,
    same_numbers,
)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """Serial reference run of the tiny study."""
    spec = tiny_study(tmp_path_factory.mktemp("serial"))
    summary = run_study(spec, options=ExecutorOptions(serial=True), progress=False)
    assert summary.computed == 12 and summary.skipped == 0
    return read_results(spec.output, complete=True)


@pytest.fixture(scope="module")
def cluster():
    """A 2-worker loopback LocalCluster shared by the module's tests."""
    from distributed import LocalCluster

    from rotorcm.apps.study import warm_up

    warm_up("ball_bearing")  # fill the numba cache before the workers start
    lc = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0")
    try:
        yield lc
    finally:
        lc.close()


def test_embedded_local_cluster_equals_serial(tmp_path, serial):
    """Default executor (embedded LocalCluster, 2 workers): identical numbers to serial."""
    spec = tiny_study(tmp_path)
    summary = run_study(spec, options=ExecutorOptions(workers=2), progress=False)
    assert summary.stats.executor == "local" and summary.stats.workers == 2
    assert summary.computed == 12 and summary.failed == 0
    table = read_results(spec.output, complete=True)
    assert table.column("point_id").to_pylist() == list(range(12))
    assert same_numbers(table, serial)
    md = table.schema.metadata
    assert md[b"rotorcm.study"].decode() == spec.source_text
    assert md[b"rotorcm.version"] == b"0.1.0"


def test_killed_worker_every_point_exactly_once(tmp_path, serial, cluster):
    """SIGKILL of a busy worker mid-study: its task is rerun; every point once, same numbers."""
    spec = tiny_study(tmp_path)
    killed: list[int] = []

    def kill_busy_worker(task_id, client):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if not busy:
            return
        pids = client.run(os.getpid, workers=[busy[0]])
        pid = pids[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    summary = run_study(spec, options=ExecutorOptions(scheduler=cluster.scheduler_address),
                        progress=False, on_task_done=kill_busy_worker)
    assert killed, "no worker was busy after the first task: the kill did not happen"
    assert summary.computed == 12
    table = read_results(spec.output, complete=True)
    assert table.column("point_id").to_pylist() == list(range(12))
    assert same_numbers(table, serial)


def test_interrupt_then_resume_computes_only_missing_points(tmp_path, serial, cluster):
    """Ctrl-C after 2 tasks keeps their parts; --resume computes exactly the other points."""
    spec = tiny_study(tmp_path)
    written: list[int] = []

    def interrupt(task_id, client):
        written.append(task_id)
        if len(written) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(spec, options=ExecutorOptions(scheduler=cluster.scheduler_address),
                  progress=False, on_task_done=interrupt)
    present = read_results(spec.output)
    done_points = sorted(present.column("point_id").to_pylist())
    assert len(done_points) == 4  # two tasks of two points
    with pytest.raises(StudyResultsError, match="--resume"):
        run_study(spec, options=ExecutorOptions(serial=True), progress=False)
    summary = run_study(spec, options=ExecutorOptions(scheduler=cluster.scheduler_address),
                        resume=True, progress=False)
    assert summary.skipped == 4 and summary.computed == 8
    missing = sorted(set(range(spec.n_tasks)) - set(written))
    assert list(summary.computed_tasks) == missing
    table = read_results(spec.output, complete=True)
    assert same_numbers(table, serial)
    again = run_study(spec, options=ExecutorOptions(serial=True), resume=True, progress=False)
    assert again.computed == 0 and again.skipped == 12


def _running_sum(x, carry):
    total = x + (carry or 0)
    return total, total


def test_run_points_on_a_scheduler_groups_by_position(cluster):
    """run_points: carry resets at each group; same answer on the cluster and serially."""
    pts = list(range(1, 8))
    want = [1, 3, 6, 4, 9, 15, 7]
    assert run_points(pts, _running_sum, points_per_group=3,
                      options=ExecutorOptions(serial=True)) == want
    got = run_points(pts, _running_sum, points_per_group=3,
                     options=ExecutorOptions(scheduler=cluster.scheduler_address))
    assert got == want
