"""What the subcommands write: created outputs removed on failure, user data never deleted.

- :func:`new_output`: a command that creates a new bag or file (``simulate``, ``import``,
  ``identify --simulate-to``) removes it again when it fails, so a failed run leaves
  nothing that reads as a finished result and the retry does not hit "already exists".
  Only what the command created is removed.
- :func:`output_dir`: an output directory (``report -o``) is created up front, an
  impossible or unwritable path is a one-line :class:`OutputError`, and a directory the
  command created is removed when it fails.
- :func:`replaceable_bag`: whether a directory that a command would delete and rewrite
  (``demo --out``, ``bags --out``) is a bag this project wrote and holds nothing else.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterable, Iterator
from pathlib import Path

from rotorcm.errors import RotorcmError

__all__ = ["OutputError", "new_output", "output_dir", "remove_created", "remove_replaced",
           "replaceable_bag"]


class OutputError(RotorcmError):
    """An output path cannot be created or written, or holds data that is not ours."""


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def remove_created(path: Path) -> None:
    """Remove ``path`` (a file, a link, or a directory tree) created by this command."""
    if path.is_symlink() or path.is_file():
        path.unlink(missing_ok=True)
    elif path.is_dir():
        shutil.rmtree(path, ignore_errors=True)


def remove_replaced(path: Path) -> None:
    """Remove the bag directory ``path`` that is about to be rewritten (checked first with
    :func:`replaceable_bag`, or ``--force``). A symbolic link is unlinked, never followed:
    nothing outside ``path`` is deleted."""
    if path.is_symlink():
        path.unlink()
    elif path.is_dir():
        shutil.rmtree(path)
    elif path.exists():
        path.unlink()


@contextlib.contextmanager
def new_output(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Context of a command creating ``path`` (which must not exist yet).

    If the body raises (any exception, Ctrl-C included), whatever now exists at ``path``
    is removed, since this command made it; the exception propagates. When ``path``
    existed before, nothing is removed.
    """
    out = Path(path)
    existed = out.exists() or out.is_symlink()
    try:
        yield out
    except BaseException:
        if not existed:
            remove_created(out)
        raise


def _first_missing(path: Path) -> Path | None:
    """Top-most directory of ``path`` that does not exist yet (None if ``path`` exists)."""
    missing = None
    for p in (path, *path.parents):
        if p.exists() or p.is_symlink():
            break
        missing = p
    return missing


@contextlib.contextmanager
def output_dir(path: str | os.PathLike[str], *, what: str = "output directory",
               ) -> Iterator[Path]:
    """Create the directory ``path`` (with parents) and yield it.

    Raises
    ------
    OutputError
        ``path`` or a parent is a file, or the directory cannot be created or written
        (permissions, read-only file system); raised before any work is done.

    If the body raises, the directories this call created are removed again; an existing
    directory and its files are left as they are.
    """
    out = Path(path)
    created = _first_missing(out)
    try:
        for p in (out, *out.parents):
            if p.exists() and not p.is_dir():
                msg = f"cannot create {what} {out}: {p} is a file, not a directory"
                raise OutputError(msg)
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".rotorcm-write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        if created is not None:
            remove_created(created)
        msg = f"cannot write {what} {out}: {_reason(exc)}"
        raise OutputError(msg) from None
    try:
        yield out
    except BaseException:
        if created is not None:
            remove_created(created)
        raise


def replaceable_bag(path: str | os.PathLike[str], *, marker: str,
                    extra_files: Iterable[str] = ()) -> str | None:
    """Why the directory ``path`` must not be deleted and rewritten (None: it may be).

    It may be when it does not exist, or when it is a bag this project wrote: a
    ``metadata.yaml`` whose ``custom_data`` holds the key ``marker`` (e.g.
    ``rotorcm.sim_params`` of a simulated bag, ``rotorcm.demo`` of the demo bag), and
    nothing but that bag's files (``metadata.yaml``, the files it lists, ``extra_files``).
    """
    from rotorcm.bag.metadata import METADATA_FILE, read_metadata_file
    from rotorcm.errors import BagError

    p = Path(path)
    if p.is_symlink():
        return f"{p} is a symbolic link"
    if not p.exists():
        return None
    if not p.is_dir():
        return f"{p} is a file, not a bag directory"
    meta_path = p / METADATA_FILE
    if not meta_path.is_file():
        return f"{p} is not a bag written by rotorcm (no {METADATA_FILE})"
    try:
        meta = read_metadata_file(meta_path)
    except BagError as exc:
        return f"{p} is not a readable bag ({exc})"
    if marker not in meta.custom_data:
        return f"{p} is not a bag written by this rotorcm command (no {marker} in custom_data)"
    ours = {METADATA_FILE, *meta.relative_file_paths, *extra_files}
    others = sorted(e.name for e in p.iterdir() if e.name not in ours or not e.is_file()
                    or e.is_symlink())
    if others:
        shown = ", ".join(others[:5]) + (", ..." if len(others) > 5 else "")
        return f"{p} holds files that are not part of the bag ({shown})"
    return None
