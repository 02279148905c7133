"""Test set-up of the applications: the shared study files (``study/study_cases.py``) import as
``study_cases`` (pytest runs with ``--import-mode=importlib``, which puts no test folder on
``sys.path``)."""

from __future__ import annotations

import sys
from pathlib import Path

_STUDY = str(Path(__file__).resolve().parent / "study")
if _STUDY not in sys.path:
    sys.path.insert(0, _STUDY)
