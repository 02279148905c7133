"""rotorcm.paths: the checkout, the shared folder beside it and the message sources."""

from __future__ import annotations

import sys

from rotorcm.paths import msgs_dir, repo_root, shared_dir


def test_repo_root_holds_the_project():
    root = repo_root()
    assert (root / "pyproject.toml").is_file() and (root / "rotorcm" / "paths.py").is_file()


def test_shared_dir_is_beside_the_checkout():
    assert shared_dir() == repo_root().parent / "shared"


def test_msgs_dir_prefers_the_installed_copy(monkeypatch, tmp_path):
    assert (msgs_dir() / "msg" / "VibrationChunk.msg").is_file()
    monkeypatch.setattr(sys, "prefix", str(tmp_path))  # no installed copy there
    assert msgs_dir() == repo_root() / "msgs_schema"
    (tmp_path / "share" / "rotorcm_msgs" / "msg").mkdir(parents=True)
    assert msgs_dir() == tmp_path / "share" / "rotorcm_msgs"
