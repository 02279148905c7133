"""rotorcm.apps.cli._bagcli: the bag subcommands' shared checks, warnings and signal handling."""

from __future__ import annotations

import argparse
import logging
import os
import signal
import threading

from rotorcm.apps.cli._bagcli import (
    add_domain_argument,
    bag_not_found,
    stop_on_signals,
    warnings_to_stderr,
)


def test_bag_not_found_names_what_and_where(tmp_path):
    assert bag_not_found(None) is None
    assert bag_not_found(str(tmp_path)) is None
    missing = str(tmp_path / "nope")
    assert bag_not_found(missing) == f"bag not found: {missing}"
    assert bag_not_found(missing, "healthy bag") == f"healthy bag not found: {missing}"


def test_bag_warnings_go_to_stderr_once_and_the_logger_is_restored(capsys):
    log = logging.getLogger("rotorcm")
    before = (list(log.handlers), log.propagate)
    with warnings_to_stderr():
        logging.getLogger("rotorcm.bag").warning("chunk 3 is truncated; skipped")
    assert capsys.readouterr().err == "WARNING: chunk 3 is truncated; skipped\n"
    assert (list(log.handlers), log.propagate) == before


def test_sigterm_calls_stop_and_the_old_handler_comes_back():
    calls = []
    old = signal.getsignal(signal.SIGTERM)
    with stop_on_signals(lambda: calls.append("stop")):
        os.kill(os.getpid(), signal.SIGTERM)
    assert calls == ["stop"] and signal.getsignal(signal.SIGTERM) is old


def test_outside_the_main_thread_signals_are_left_alone():
    seen = []

    def run() -> None:
        with stop_on_signals(lambda: None):
            seen.append(signal.getsignal(signal.SIGTERM))

    old = signal.getsignal(signal.SIGTERM)
    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert seen == [old]


def test_domain_and_trailing_ros_arguments():
    p = argparse.ArgumentParser()
    add_domain_argument(p)
    a = p.parse_args(["--domain-id", "7", "--ros-args", "-r", "__ns:=/m1"])
    assert a.domain_id == 7 and a.ros_args == ["-r", "__ns:=/m1"]
    assert p.parse_args([]).domain_id is None
