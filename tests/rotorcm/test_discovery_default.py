"""In-process graphs of the CLI (demo, record, play) default to LOCALHOST discovery too."""

from __future__ import annotations

import os

from rotorcm.apps.cli._bagcli import ros_context
from rotorcm.ros.main import DISCOVERY_VAR
from rotorcm.ros.testing import RosGraph


def test_cli_graphs_default_discovery_to_localhost(monkeypatch, capsys):
    monkeypatch.delenv(DISCOVERY_VAR, raising=False)
    with RosGraph():
        assert os.environ[DISCOVERY_VAR] == "LOCALHOST"
    assert "discovery limited to this host" in capsys.readouterr().err
    monkeypatch.setenv(DISCOVERY_VAR, "SUBNET")  # a user's choice is kept, silently
    with ros_context(None):
        assert os.environ[DISCOVERY_VAR] == "SUBNET"
    assert "discovery" not in capsys.readouterr().err
    monkeypatch.delenv(DISCOVERY_VAR)
    with ros_context(None):
        assert os.environ[DISCOVERY_VAR] == "LOCALHOST"
