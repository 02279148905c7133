"""rotorcm.apps.warmup: the one kernel warm-up (make test / demo, and a study's workers)."""

from __future__ import annotations

import pytest

from rotorcm.apps import warmup
from rotorcm.errors import ParameterError


def test_a_failing_stage_is_reported_not_fatal(monkeypatch, capsys):
    ran = []

    def ok() -> None:
        ran.append("ok")

    def broken() -> None:
        msg = "no compiler"
        raise RuntimeError(msg)

    monkeypatch.setattr(warmup, "STAGES", {"first": ok, "second": broken, "third": ok})
    times = warmup.warm_up()
    assert list(times) == ["first", "third"] and ran == ["ok", "ok"]
    out = capsys.readouterr().out
    assert "[warmup] second: skipped (RuntimeError: no compiler)" in out
    assert out.strip().splitlines()[-1].startswith("[warmup] numba kernels ready: first ")
    assert list(warmup.warm_up(verbose=False)) == ["first", "third"]
    assert capsys.readouterr().out == ""


def test_every_stage_is_named():
    assert set(warmup.STAGES) == {"simulator", "analyzer", "gas bearing"}


def test_study_warm_up_runs_the_model_and_refuses_unknown_ones():
    assert warmup.warm_up_model("ball_bearing") >= 0.0
    with pytest.raises(ParameterError, match="model"):
        warmup.warm_up_model("magnetic")
