"""Start-up of the node console scripts (subprocesses with ``--ros-args -p``).

A bad override prints one ``ERROR:`` line naming parameter, value and range and exits 1 with
no traceback; an int for a double is coerced; an undeclared override is warned about with
the closest declared names; with ROS_AUTOMATIC_DISCOVERY_RANGE unset the node says it
limits discovery to LOCALHOST. Each case fails before the node spins (about 1 s), except the
one started node, stopped with SIGINT.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from rotorcm.paths import repo_root
from rotorcm.ros.testing import next_domain_id


def _env(**extra: str) -> dict[str, str]:
    env = dict(os.environ, PYTHONUNBUFFERED="1", ROS_DOMAIN_ID=str(next_domain_id()))
    env["PYTHONPATH"] = os.pathsep.join([str(repo_root()), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def _run(module: str, *params: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    args = [sys.executable, "-m", module, "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=_env())


def _error_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("ERROR:")]


@pytest.mark.parametrize(("module", "param", "expected"), [
    ("fault_analyzer_node.node", "window_s:=1e6",
     "ERROR: invalid parameter window_s=1000000.0: allowed [0.05, 600]"),
    ("fault_analyzer_node.node", "hop_s:=5.0",
     "ERROR: invalid parameter hop_s=5.0: allowed <= window_s = 4 s"),
    ("fault_analyzer_node.node", "window_s:=fast", "ERROR: invalid parameter window_s='fast'"),
    ("rotor_sim_node.node", "radial_gap_m:=0.5",
     "ERROR: invalid parameter radial_gap_m=0.5: allowed [0, 0.001]"),
    ("rotor_sim_node.node", "excitation_direction:=z",
     "ERROR: invalid parameter excitation_direction='z': allowed x | y"),
])
def test_bad_override_one_error_line_exit_1(module, param, expected):
    """One ERROR: line with parameter, value and range; exit 1; no traceback."""
    res = _run(module, param)
    out = res.stdout + res.stderr
    assert res.returncode == 1, out
    assert "Traceback" not in out, out
    errors = _error_lines(res.stderr)
    assert len(errors) == 1 and errors[0].startswith(expected), out


def test_malformed_ros_args_error_line():
    """An unparsable -p rule is an ERROR line too, not an RCLError traceback."""
    res = _run("fault_analyzer_node.node", "window_s")
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    assert len(_error_lines(res.stderr)) == 1, res.stderr


@pytest.fixture(scope="module")
def started_analyzer():
    """fault_analyzer_node with an int window, a typo and no discovery range, then SIGINT."""
    env = _env()
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    proc = subprocess.Popen([sys.executable, "-m", "fault_analyzer_node.node", "--ros-args",
                             "-p", "window_s:=6", "-p", "speed_rpm:=1500.0"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, "")),
                              daemon=True)
    reader.start()
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and proc.poll() is None \
            and not any("speed_rpm" in line for line in lines):
        time.sleep(0.05)
    time.sleep(0.3)
    running = proc.poll() is None
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(timeout=20.0)
    except subprocess.TimeoutExpired:
        proc.kill()
        code = proc.wait()
    reader.join(timeout=5.0)
    return running, code, "".join(lines)


def test_int_override_for_double_starts(started_analyzer):
    """-p window_s:=6 (an int) is coerced: the node runs and stops cleanly on SIGINT."""
    running, code, out = started_analyzer
    assert running and code == 0, out
    assert "Traceback" not in out and not _error_lines(out), out


def test_undeclared_override_warned(started_analyzer):
    """speed_rpm is named, with the declared shaft_speed_rpm as the suggestion."""
    _, _, out = started_analyzer
    warn = [line for line in out.splitlines() if "speed_rpm" in line]
    assert warn and "WARN" in warn[0] and "unknown parameter 'speed_rpm'" in warn[0], out
    assert "shaft_speed_rpm" in warn[0]


def test_localhost_discovery_by_default_said(started_analyzer):
    """With ROS_AUTOMATIC_DISCOVERY_RANGE unset the node says it uses LOCALHOST."""
    _, _, out = started_analyzer
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE was unset" in out and "LOCALHOST" in out, out
