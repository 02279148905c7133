"""Engine options and serial semantics (cluster runs are in test_study_runner.py)."""

from __future__ import annotations

import pytest

from rotorcm.apps.study import EngineError, ExecutorOptions, run_groups, run_points
from rotorcm.errors import ParameterError


def _running_sum(x, carry):
    total = x + (carry or 0)
    return total, total


def test_serial_groups_carry_and_ids():
    """Each group starts with carry None; on_group gets the given ids in order."""
    seen = []
    stats = run_groups([[1, 2], [3, 4, 5]], _running_sum, ids=[7, 9],
                       options=ExecutorOptions(serial=True),
                       on_group=lambda gid, res: seen.append((gid, res)))
    assert seen == [(7, [1, 3]), (9, [3, 7, 12])]
    assert stats.points == 5 and stats.groups == 2 and stats.executor == "serial"


def test_run_points_keeps_point_order():
    """Results come back in point order, grouped by position only."""
    got = run_points(list(range(10)), _running_sum, points_per_group=4,
                     options=ExecutorOptions(serial=True))
    assert got == [0, 1, 3, 6, 4, 9, 15, 22, 8, 17]


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"workers": 0}, "workers"),
    ({"retries": -1}, "retries"),
    ({"serial": True, "scheduler": "tcp://127.0.0.1:8786"}, "scheduler"),
    ({"connect_timeout_s": 0.0}, "connect_timeout_s"),
])
def test_bad_options(kwargs, name):
    """Invalid executor options name the option."""
    with pytest.raises(ParameterError, match=name):
        ExecutorOptions(**kwargs)


def test_unreachable_scheduler_is_an_engine_error():
    """No scheduler at the address: EngineError naming it, after the connect timeout."""
    opts = ExecutorOptions(scheduler="tcp://127.0.0.1:9", connect_timeout_s=1.0)
    with pytest.raises(EngineError, match=r"127\.0\.0\.1:9"):
        run_groups([[1]], _running_sum, options=opts)
