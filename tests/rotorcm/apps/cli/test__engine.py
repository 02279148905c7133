"""rotorcm.apps.cli._engine: the executor-option conflicts of the batch commands."""

from __future__ import annotations

import pytest

from rotorcm.apps.cli._engine import engine_option_error


@pytest.mark.parametrize(("serial", "workers", "scheduler", "match"), [
    (True, 2, None, "--serial runs in this process"),
    (True, None, "tcp://h:8786", "--serial runs in this process"),
    (False, 2, "tcp://h:8786", "an existing cluster (--scheduler) has its own workers"),
    (False, 0, None, "--workers must be >= 1, got 0"),
    (False, -3, None, "--workers must be >= 1, got -3"),
])
def test_conflicting_executor_options_are_named(serial, workers, scheduler, match):
    """Each conflict gets its own message (the CLI prints it before any work)."""
    msg = engine_option_error(serial=serial, workers=workers, scheduler=scheduler)
    assert msg is not None and match in msg


@pytest.mark.parametrize(("serial", "workers", "scheduler"), [
    (True, None, None), (False, None, None), (False, 2, None), (False, None, "tcp://h:8786"),
])
def test_compatible_executor_options_pass(serial, workers, scheduler):
    assert engine_option_error(serial=serial, workers=workers, scheduler=scheduler) is None
