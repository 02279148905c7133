"""``rotorcm view`` from the command line: argument errors, a bag served until --duration-s,
the live graph served and stopped."""

from __future__ import annotations

import time

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.paths import repo_root
from rotorcm.ros.testing import next_domain_id

BAG = str(repo_root() / "bags" / "unbalance")


@pytest.mark.parametrize(("argv", "match"), [
    (["view", "no/such/bag"], "bag not found: no/such/bag"),
    (["view", "--port", "70000"], "--port must be in 0..65535"),
    (["view", BAG, "--rate", "-1"], "--rate and --duration-s must be >= 0"),
    (["view", "--max-sample-rate-hz", "0"], "--max-sample-rate-hz must be > 0"),
    (["view", BAG, "--window-s", "0"], "--window-s and --hop-s must be > 0"),
    (["view", "--bearing", "nope"], "unknown bearing preset 'nope'"),
])
def test_bad_arguments_are_one_line_errors(argv, match, capsys):
    assert main(argv) == 1
    assert match in capsys.readouterr().err


def test_bag_served_to_its_end(capsys):
    """--no-wait --rate 0: the whole bag is sent, then served until --duration-s."""
    t0 = time.monotonic()
    assert main(["view", BAG, "--port", "0", "--no-wait", "--rate", "0", "--no-analysis",
                 "--duration-s", "2"]) == 0
    assert time.monotonic() - t0 >= 2.0  # not a timing bound: it waited for the deadline
    out = capsys.readouterr().out
    assert "end of the bag; serving the last messages until --duration-s" in out
    assert "serving bag" in out and "ws://127.0.0.1:" in out
    assert "sent 75 messages in 1 pass(es), 0 analysed windows" in out


def test_live_graph_served_until_duration(capsys):
    assert main(["view", "--port", "0", "--duration-s", "1.5", "--domain-id",
                 str(next_domain_id())]) == 0
    out = capsys.readouterr().out
    assert "serving the ROS graph" in out and "served topics (messages):" in out


def test_bag_view_needs_no_ros():
    """`rotorcm view BAG` serves a bag without importing rclpy (a fresh interpreter)."""
    import subprocess
    import sys

    code = ("import sys; from rotorcm.apps.cli.main import main; "
            f"rc = main(['view', {BAG!r}, '--port', '0', '--no-wait', '--rate', '0', "
            "'--no-analysis', '--duration-s', '0.5']); "
            "print('rc', rc, 'rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.strip().endswith("rc 0 False")
