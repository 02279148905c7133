"""Every ``>>>`` example in the packages' docstrings runs and shows what it prints.

The modules are found by their text, so a new example is checked without registering it.
"""

from __future__ import annotations

import doctest
import importlib

import pytest

from rotorcm.paths import repo_root

PACKAGES = ("rotorcm", "rotor_sim_node", "fault_analyzer_node")
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _modules_with_examples() -> list[str]:
    root = repo_root()
    out = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            if ">>>" in path.read_text(encoding="utf-8"):
                parts = path.relative_to(root).with_suffix("").parts
                out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


MODULES = _modules_with_examples()


def test_examples_are_found():
    assert len(MODULES) >= 10, MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=False)
    assert result.attempted > 0, f"{name}: '>>>' found but no example collected"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"
