"""setup.py shim for colcon's ament_python build type (metadata lives in pyproject.toml).

colcon runs ``setup.py`` and reads its ``data_files``: the ament resource index marker,
``package.xml``, the launch files and the Foxglove layout (rotorcm/ament.py, loaded by path
so that nothing of the project is imported at build time).
"""

import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.dist import Distribution

_spec = importlib.util.spec_from_file_location(
    "_rotorcm_ament", Path(__file__).resolve().parent / "rotorcm" / "ament.py")
_ament = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ament)



class _Distribution(Distribution):
    """colcon-python-setup-py reads the distribution's attributes back with
    ``ast.literal_eval``; ``requires-python`` from pyproject.toml is a ``SpecifierSet`` there,
    whose repr is no literal (colcon then fails with "invalid syntax"): keep its text."""

    def parse_config_files(self, *args, **kwargs):
        super().parse_config_files(*args, **kwargs)
        for obj in (self, self.metadata):
            value = getattr(obj, "python_requires", None)
            if value is not None and not isinstance(value, str):
                obj.python_requires = str(value)


setup(distclass=_Distribution, data_files=_ament.data_files(Path(__file__).resolve().parent))
