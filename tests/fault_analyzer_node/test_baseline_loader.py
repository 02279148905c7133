"""Baseline paths confined to baseline_dir (no file-existence oracle) and the background
loader (latest request wins, failures reported, the worker never dies). No ROS."""

from __future__ import annotations

import threading

import pytest

from fault_analyzer_node.baseline_loader import BaselineLoader, resolve_baseline_path
from rotorcm.errors import BagError, ParameterError


@pytest.fixture
def tree(tmp_path):
    """base/ with a directory bag, an .mcap file, a non-bag and a symlink to /etc;
    outside/ with a bag next to it."""
    base = tmp_path / "base"
    (base / "healthy").mkdir(parents=True)
    (base / "healthy" / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    (base / "run.mcap").write_bytes(b"\x89MCAP0\r\n")
    (base / "notes.txt").write_text("x")
    (base / "etc").symlink_to("/etc")
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "metadata.yaml").write_text("x")
    return tmp_path


def test_paths_inside_resolve(tree):
    base = tree / "base"
    assert resolve_baseline_path("healthy", str(base)) == base / "healthy"
    assert resolve_baseline_path(str(base / "run.mcap"), str(base)) == base / "run.mcap"
    assert resolve_baseline_path("healthy/../run.mcap", str(base)) == base / "run.mcap"


@pytest.mark.parametrize("value", ["/etc/shadow", "/etc/no_such_file_42", "/etc",
                                   "../outside", "{tree}/outside", "etc/passwd", "etc",
                                   "healthy/../../outside", "notes.txt", "no_such_bag",
                                   ".", ""])
def test_refusals_are_identical_and_name_no_path(tree, value):
    """Outside (existing or not, via .., via a symlink) or not a bag: one reason, which
    names no path but the value itself."""
    value = value.format(tree=tree)
    with pytest.raises(ParameterError) as info:
        resolve_baseline_path(value, str(tree / "base"))
    err = info.value
    assert err.name == "baseline_bag"
    assert err.allowed == "a bag directory or .mcap file under baseline_dir"
    text = str(err).replace(repr(value), "")
    assert str(tree) not in text and "/etc" not in text and "MCAP" not in text


def test_empty_baseline_dir_disables(tree):
    with pytest.raises(ParameterError, match="run-time baselines are disabled"):
        resolve_baseline_path(str(tree / "base" / "healthy"), "")


def _loader():
    done = {"loaded": [], "failed": []}
    event = threading.Event()

    def loaded(key, value):
        done["loaded"].append((key, value))
        event.set()

    def failed(key, exc):
        done["failed"].append((key, exc))
        event.set()

    return BaselineLoader(on_loaded=loaded, on_failed=failed), done, event


def test_submit_returns_at_once_and_latest_wins():
    """A blocked load does not block submit; a superseded result is dropped."""
    loader, done, event = _loader()
    gate = threading.Event()
    try:
        loader.submit("slow", lambda: gate.wait(10.0) and "slow-result")
        assert loader.state.state == "loading"
        loader.submit("fast", lambda: "fast-result")  # supersedes "slow"
        gate.set()
        assert event.wait(10.0) and loader.wait_idle(10.0)
        assert done["loaded"] == [("fast", "fast-result")] and done["failed"] == []
        assert loader.state.state == "loaded" and loader.state.key == "fast"
    finally:
        loader.close()


@pytest.mark.parametrize("exc", [BagError("bag truncated"), ValueError("argmax of empty")])
def test_failure_reported_and_worker_survives(exc):
    loader, done, event = _loader()

    def boom():
        raise exc

    try:
        loader.submit("bad", boom)
        assert event.wait(10.0) and loader.wait_idle(10.0)
        assert done["failed"] == [("bad", exc)] and loader.state.state == "failed"
        assert str(exc) in loader.state.message
        event.clear()
        loader.submit("good", lambda: 1)
        assert event.wait(10.0) and done["loaded"] == [("good", 1)]
    finally:
        loader.close()


def test_close_stops_the_worker():
    loader, _, _ = _loader()
    loader.close()
    assert not loader._thread.is_alive()
