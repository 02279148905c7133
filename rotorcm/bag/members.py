"""Files of a bag directory: every path a bag names must stay inside the bag directory.

A bag's ``metadata.yaml`` lists its storage files in ``relative_file_paths``. A crafted
bag can list ``../victim/x.mcap``, ``/etc/passwd`` or a symbolic link leading out of the
directory; reading, ``rotorcm info`` and ``rotorcm repair`` (which renames the files it
repairs) must never touch such a file. :func:`bag_member` is the one check they all use.
"""

from __future__ import annotations

import os
from pathlib import Path, PurePosixPath, PureWindowsPath

from rotorcm.errors import BagError

__all__ = ["bag_member"]


def bag_member(bag_dir: str | os.PathLike[str], name: str) -> Path:
    """Path of the file ``name`` of the bag directory ``bag_dir``, checked to stay inside it.

    Parameters
    ----------
    bag_dir : str or Path
        The bag directory.
    name : str
        A path relative to the bag directory (an entry of ``relative_file_paths``, or the
        name of a file found in the directory).

    Returns
    -------
    Path
        ``bag_dir / name`` (not resolved: the caller sees the name the bag uses).

    Raises
    ------
    BagError
        ``name`` is empty, absolute, contains ``..``, or resolves (through a symbolic link)
        to a place outside the bag directory; the message names the path and the reason.
    """
    bag = Path(bag_dir)
    text = str(name)
    where = f"{bag}: file path {text!r} in the bag"
    if not text.strip():
        msg = f"{where} is empty"
        raise BagError(msg)
    if PurePosixPath(text).is_absolute() or PureWindowsPath(text).is_absolute() \
            or PureWindowsPath(text).drive:
        msg = f"{where} is absolute; a bag only names files inside its own directory"
        raise BagError(msg)
    if ".." in PurePosixPath(text.replace("\\", "/")).parts:
        msg = f"{where} contains '..'; a bag only names files inside its own directory"
        raise BagError(msg)
    path = bag / text
    root = bag.resolve()
    real = path.resolve()
    if real != root and not real.is_relative_to(root):
        msg = (f"{where} leads outside the bag directory (a symbolic link to {real}); "
               "a bag only names files inside its own directory")
        raise BagError(msg)
    return path
