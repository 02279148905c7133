"""The suite as the ament package ``rotorcm``: what an install prefix holds (no ROS import).

A ROS 2 tool finds a package through the ament resource index of each prefix on
``AMENT_PREFIX_PATH`` [1]_: ``ros2 run rotorcm rotor_sim_node`` and ``ros2 pkg executables``
look for the marker ``share/ament_index/resource_index/packages/rotorcm`` and then for
executable files in ``lib/rotorcm/``; ``ros2 launch rotorcm demo.launch.py`` looks in
``share/rotorcm/`` (``package.xml``, ``launch/``). Two routes fill a prefix:

- colcon (``ament_python`` build type): ``setup.py`` passes :func:`data_files` to setuptools
  and ``setup.cfg`` puts the console scripts in ``lib/rotorcm``;
- ``make env`` (pip, editable, into the venv): pip installs neither data files of an
  editable project nor scripts outside ``bin/``, so :func:`install_prefix` writes the same
  files into the venv prefix and links ``lib/rotorcm/<name>`` to ``bin/<name>``
  (``python -m rotorcm.ament PREFIX``).

This module imports nothing of the project (``setup.py`` loads it by path).

References
----------
.. [1] ament/ament_cmake ``doc/resource_index.md``; ros2/ros2cli ``ros2pkg/api/__init__.py``
   (``get_executable_paths``: executable files under ``<prefix>/lib/<package>``).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

__all__ = ["EXECUTABLES", "PACKAGE", "data_files", "install_prefix", "main"]

PACKAGE = "rotorcm"
#: console scripts (pyproject ``[project.scripts]``) that ``ros2 run rotorcm`` starts
EXECUTABLES = ("rotorcm", "rotor_sim_node", "fault_analyzer_node")
_ROOT = Path(__file__).resolve().parents[1]
_MARKER_DIR = "share/ament_index/resource_index/packages"


def data_files(root: str | os.PathLike[str] = _ROOT) -> list[tuple[str, list[str]]]:
    """``[(destination dir, [source files relative to root])]`` as setuptools' ``data_files``.

    The marker (``resource/rotorcm``, empty), ``package.xml``, the launch files and the
    Foxglove layout.
    """
    r = Path(root)

    def rel(pattern: str) -> list[str]:
        return sorted(str(p.relative_to(r)) for p in r.glob(pattern))

    return [
        (_MARKER_DIR, [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", rel("launch/*.launch.py")),
        (f"share/{PACKAGE}/foxglove", rel("docs/foxglove/*.json")),
    ]


def install_prefix(prefix: str | os.PathLike[str], *, root: str | os.PathLike[str] = _ROOT,
                   bin_dir: str | os.PathLike[str] | None = None) -> list[Path]:
    """Write the ament files of the package into ``prefix``; returns the paths written.

    Copies :func:`data_files` under ``prefix`` and makes ``lib/rotorcm/<name>`` a symbolic
    link to the console script ``<bin_dir>/<name>`` (default ``<prefix>/bin``) for every
    name of :data:`EXECUTABLES`. Only the package's own paths are replaced (the marker,
    ``share/rotorcm/...``, ``lib/rotorcm/<name>``); running it again is harmless.

    Raises
    ------
    FileNotFoundError
        A source file or a console script is missing (the project is not installed in
        ``bin_dir``).
    """
    pre = Path(prefix)
    src = Path(root)
    bindir = Path(bin_dir) if bin_dir is not None else pre / "bin"
    written: list[Path] = []
    for dest, files in data_files(src):
        (pre / dest).mkdir(parents=True, exist_ok=True)
        for name in files:
            target = pre / dest / Path(name).name
            shutil.copyfile(src / name, target)
            written.append(target)
    libdir = pre / "lib" / PACKAGE
    libdir.mkdir(parents=True, exist_ok=True)
    for exe in EXECUTABLES:
        script = bindir / exe
        if not script.is_file():
            msg = f"console script {script} not found: install the project first (pip install)"
            raise FileNotFoundError(msg)
        link = libdir / exe
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to(os.path.relpath(script, libdir))
        written.append(link)
    return written


def main(argv: list[str] | None = None) -> int:
    """``python -m rotorcm.ament PREFIX``: :func:`install_prefix` into PREFIX."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m rotorcm.ament PREFIX", file=sys.stderr)
        return 2
    try:
        paths = install_prefix(args[0])
    except FileNotFoundError as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 1
    print(f"ament package {PACKAGE}: {len(paths)} files in {args[0]} "
          f"(share/{PACKAGE}, lib/{PACKAGE}, the resource index marker)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
