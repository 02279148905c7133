"""fault_analyzer_node.fit_worker (no ROS): fits off the caller's thread, failures as notes,
and which fit a window may show."""

from __future__ import annotations

import math
import threading

import pytest

from fault_analyzer_node.fit_worker import (
    FitAnswer,
    FitJob,
    FitResult,
    FitState,
    FittedFault,
    FitWorker,
    WorkerMode,
    fit_ranking,
    run_job,
    size_text,
    window_note,
)
from rotorcm.ros.testing import wait_for

SIZE = {"parameter": "inner_waviness_pmax_m", "value": 1.4e-6, "low": 1.2e-6, "high": 1.6e-6,
        "unit": "m", "identifiable": True, "order": 9}
FIT = FittedFault(type="inner_race_waviness", confidence=0.9, size=SIZE, misfit=0.4)


def _job(end_ns: int = 5_000_000_000, generation: int = 0) -> FitJob:
    return FitJob(diagnosis=None, blocks=(), machine=None,  # type: ignore[arg-type]
                  window_end_ns=end_ns, generation=generation)


def _answer(job: FitJob) -> FitAnswer:
    return FitAnswer(faults=(FIT,))


def _boom(job: FitJob) -> FitAnswer:
    raise ValueError("the forward model diverged")


def test_run_job_turns_every_failure_into_a_note():
    assert run_job(_answer, _job()).faults == (FIT,)
    failed = run_job(_boom, _job())
    assert not failed.ok and failed.note == "fit failed: ValueError: the forward model diverged"
    wrong = run_job(lambda job: {"size": 1.0}, _job())  # type: ignore[arg-type,return-value]
    assert wrong.note == "fit failed: the forward model returned dict, not a FitAnswer"
    nan = FittedFault(type="unbalance", confidence=0.8, misfit=0.5,
                      size=dict(SIZE, parameter="eccentricity_m", value=math.nan))
    res = run_job(lambda job: FitAnswer(faults=(nan, FIT)), _job())
    assert res.faults[0].size is None and res.faults[0].note == \
        "fit diverged (non-finite estimate)"
    assert res.faults[1] == FIT and res.ok  # the other hypothesis keeps its size
    long = run_job(lambda job: (_ for _ in ()).throw(RuntimeError("x" * 1000)), _job())
    assert len(long.note) < 400 and long.note.endswith("…")


def test_thread_worker_survives_a_raising_fit_and_a_timeout():
    release = threading.Event()
    calls = []

    def fit(job: FitJob) -> FitAnswer:
        calls.append(job.window_end_ns)
        if job.window_end_ns == 1:
            raise SystemExit(3)  # not even an Exception: still a note
        if job.window_end_ns == 2:
            release.wait(10.0)
        return FitAnswer(faults=(FIT,))

    worker = FitWorker(fit, mode=WorkerMode.THREAD, timeout_s=0.3,
                       warm_up=lambda: calls.append("warm"))
    worker.prepare()  # the worker starts (and warms up) before the first job
    assert wait_for(lambda: calls == ["warm"], 5.0)
    try:
        assert worker.submit(_job(1)).result(5.0).note == "fit failed: SystemExit: 3"
        hung = worker.submit(_job(2)).result(5.0)
        assert hung.note == "fit timed out after 0.3 s (the thread was abandoned)"
        release.set()
        done = worker.submit(_job(3)).result(5.0)
        assert done.ok and done.window_end_ns == 3 and not worker.busy
    finally:
        release.set()
        worker.close()
    assert worker.submit(_job(4)).result(1.0).note == "fit worker closed"
    assert calls == ["warm", 1, 2, "warm", 3]  # the abandoned thread's pool was replaced


def test_process_worker_restarts_after_a_timeout():
    """A spawned worker process: a fit longer than the timeout (here the process start
    itself) ends with a note and a new process serves the next job; an exception raised in
    the process comes back as a note."""
    timeout = [0.05]
    worker = FitWorker(len, mode=WorkerMode.PROCESS,  # type: ignore[arg-type]
                       timeout_s=lambda: timeout[0])
    try:
        first = worker.submit(_job(1)).result(30.0)
        assert first.note == "fit timed out after 0.05 s (its worker process was restarted)"
        timeout[0] = 60.0
        second = worker.submit(_job(2)).result(90.0)
        assert second.note.startswith("fit failed: TypeError: object of type 'FitJob' has no "
                                      "len()"), second.note
    finally:
        worker.close()


def test_fit_state_drops_stale_and_vanished_fits():
    state = FitState()
    gen = state.generation
    res = FitResult(window_end_ns=5_000_000_000, generation=gen, faults=(FIT,), fit_s=1.5)
    assert state.accept(res) and state.result is res
    faults = [{"type": "inner_race_waviness", "confidence": 0.9},
              {"type": "unbalance", "confidence": 0.4}]
    same = state.annotate(faults, 5_000_000_000, "no fit")
    assert same[0]["size"] == SIZE and same[0]["misfit"] == 0.4
    assert same[0]["size_note"] == "fit of this window (1.5 s)"
    assert "size" not in same[1] and same[1]["size_note"] == "no fit"
    later = state.annotate(faults, 7_000_000_000)
    assert later[0]["size_note"] == "fit of the window ending at 5.000 s, 2.0 s earlier"
    # the fitted hypothesis is no longer reported: the fit is dropped for good
    gone = state.annotate(faults[1:], 8_000_000_000)
    assert "size" not in gone[0] and state.result is None
    assert state.reason == "the fitted hypothesis is no longer reported"
    assert "size" not in state.annotate(faults, 9_000_000_000, state.reason)[0]
    # a result of a job submitted before a reset is not shown
    state.accept(res)
    state.reset("window restarted (gap)")
    assert not state.accept(res) and state.result is None
    assert state.reason == "window restarted (gap)"
    # a failed fit of the current generation: its note is the reason
    assert state.accept(FitResult(1, state.generation, note="fit timed out"))
    assert state.reason == "fit timed out"


@pytest.mark.parametrize(("size", "key", "text"), [
    (SIZE, "estimated inner_waviness_pmax (µm)", "1.4 [1.2, 1.6]"),
    ({"parameter": "outer_spall_depth_m", "value": 2e-5, "low": 2e-5, "high": 1e-4,
      "unit": "m", "identifiable": False}, "estimated outer_spall_depth (µm)",
     "≥ 20 (the response saturates)"),
    ({"parameter": "journal_damping_n_s_per_m", "value": 150.0, "low": 120.0, "high": 180.0,
      "unit": "N s/m"}, "estimated journal_damping_n_s_per_m (N s/m)", "150 [120, 180]"),
    # a spall: its width in mrad with the arc on the race (mm), the depth beside it
    ({"parameter": "outer_spall_width_rad", "value": 0.052, "low": 0.045, "high": 0.06,
      "unit": "rad", "identifiable": True, "arc_length_m": 1.86e-3,
      "depth": {"value": 3.2e-6, "low": 3.2e-6, "high": 1e-3, "bounded_below": True}},
     "estimated outer_spall_width (mrad)",
     "52 [45, 60] = arc 1.86 mm; depth ≥ 3.2 µm (the response saturates)"),
])
def test_size_text_shows_lengths_in_micrometres(size, key, text):
    assert size_text(size) == (key, text)


def test_window_note_names_the_window():
    res = FitResult(window_end_ns=3_500_000_000, generation=0, faults=(FIT,), fit_s=2.25)
    assert window_note(res, 3_500_000_000) == "fit of this window (2.2 s)"
    assert window_note(res, 4_500_000_000) == \
        "fit of the window ending at 3.500 s, 1.0 s earlier"


def test_reports_are_ordered_by_confidence_times_fit_weight_only_while_a_fit_is_shown():
    """A badly fitted top hypothesis (weight 0.1) falls behind a well-fitted one; without a
    current fit (after a reset) the classifier's order is kept."""
    bad = FittedFault(type="inner_race_waviness", confidence=0.9, size=SIZE, misfit=2.5,
                      weight=0.1)
    good = FittedFault(type="inner_race_defect", confidence=0.6, size=SIZE, misfit=0.7)
    state = FitState()
    state.accept(FitResult(5, state.generation, (bad, good)))
    faults = [{"type": "inner_race_waviness", "confidence": 0.9},
              {"type": "unbalance", "confidence": 0.5},
              {"type": "inner_race_defect", "confidence": 0.6}]
    out = state.annotate(faults, 5)
    # 0.9 x 0.1 = 0.09 < 0.5 x 1 (not fitted) < 0.6 x 1
    assert [f["type"] for f in out] == ["inner_race_defect", "unbalance",
                                       "inner_race_waviness"]
    # the unrounded confidences decide a tie of the rounded ones
    tie = [{"type": "unbalance", "confidence": 0.5}, {"type": "inner_race_defect",
                                                       "confidence": 0.5}]
    assert [f["type"] for f in state.annotate(tie, 5, confidences=[0.5001, 0.5004])] == \
        ["inner_race_defect", "unbalance"]
    state.reset("window restarted (gap)")
    assert [f["type"] for f in state.annotate(faults, 6)] == [f["type"] for f in faults]
    assert fit_ranking([0.5, 0.5], [1.0, 1.0]) == [0, 1]  # ties keep the order
    with pytest.raises(ValueError, match="2 confidences but 1 weights"):
        fit_ranking([0.5, 0.4], [1.0])


def test_top_is_the_first_hypothesis_annotate_lists():
    """FitState.top picks the hypothesis annotate puts first (confidence × fit weight while
    a fit is shown; the classifier's first without one, or when no fitted type is
    reported), and forgets nothing."""
    def sized(kind, conf, weight):
        return FittedFault(kind, conf, {"parameter": "x_m", "value": 1e-6, "low": 1e-6,
                                        "high": 1e-6, "unit": "m"}, misfit=1.0, weight=weight)

    state = FitState()
    types, conf = ["unbalance", "outer_race_defect"], [0.9, 0.6]
    assert state.top(types, conf) == (0, None)
    res = FitResult(7, state.generation, (sized("unbalance", 0.9, 0.1),
                                          sized("outer_race_defect", 0.6, 1.0)))
    state.accept(res)
    faults = [{"type": t, "confidence": c} for t, c in zip(types, conf, strict=True)]
    first = state.annotate(faults, 7)[0]["type"]
    assert state.top(types, conf) == (1, res) and types[1] == first
    assert state.top(["ball_defect"], [0.8]) == (0, None) and state.result is res
    with pytest.raises(ValueError):
        state.top(types, [0.9])
