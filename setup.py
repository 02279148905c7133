"""setup.py shim for colcon's ament_python build type (metadata lives in pyproject.toml).

colcon runs ``setup.py`` and reads its ``data_files``: the ament resource index marker,
``package.xml``, the launch files and the Foxglove layout (rotorcm/ament.py, loaded by path
so that nothing of the project is imported at build time).
"""

import importlib.util
from pathlib import Path

from setuptools import setup

_spec = importlib.util.spec_from_file_location(
    "_rotorcm_ament", Path(__file__).resolve().parent / "rotorcm" / "ament.py")
_ament = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ament)

setup(data_files=_ament.data_files(Path(__file__).resolve().parent))
