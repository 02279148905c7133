"""Which code produced a result: the package version and, in a git checkout, the commit."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

from rotorcm.paths import repo_root

__all__ = ["source_revision"]


def _git(root: Path, *args: str) -> str:
    out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                         timeout=5.0, check=True)
    return out.stdout.strip()


@functools.lru_cache(maxsize=8)
def source_revision(root: Path | None = None) -> str:
    """Commit of the source checkout (``<sha>``, ``<sha>+dirty`` with uncommitted changes to
    tracked files), or ``"unknown"`` outside a git checkout or without git.

    Parameters
    ----------
    root : Path, optional
        Checkout to ask (default: :func:`rotorcm.paths.repo_root`).
    """
    root = repo_root() if root is None else Path(root)
    if not (root / ".git").exists():
        return "unknown"
    try:
        sha = _git(root, "rev-parse", "HEAD")
        dirty = _git(root, "status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{sha}+dirty" if dirty else sha

