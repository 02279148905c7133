"""Provenance of results: git commit of the checkout, 'unknown' elsewhere."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from rotorcm.provenance import source_revision


@pytest.mark.skipif(shutil.which("git") is None, reason="git not installed")
def test_revision_of_a_checkout_and_its_dirty_mark(tmp_path):
    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)

    git("init", "-q")
    (tmp_path / "a.txt").write_text("1")
    git("add", "a.txt")
    git("-c", "user.email=t@example.org", "-c", "user.name=t", "commit", "-qm", "one")
    sha = subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "HEAD"], check=True,
                         capture_output=True, text=True).stdout.strip()
    assert source_revision(tmp_path) == sha
    (tmp_path / "a.txt").write_text("2")
    source_revision.cache_clear()
    assert source_revision(tmp_path) == f"{sha}+dirty"
    (tmp_path / "untracked.txt").write_text("x")  # untracked files do not count
    (tmp_path / "a.txt").write_text("1")
    source_revision.cache_clear()
    assert source_revision(tmp_path) == sha


def test_outside_a_checkout_the_revision_is_unknown(tmp_path):
    assert source_revision(tmp_path) == "unknown"

