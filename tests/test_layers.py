"""Every import points down (issue 18): core -> node packages -> applications.

Layers, from the bottom:

* **core**: ``rotorcm`` and its subpackages except ``rotorcm.apps``;
* **middle**: ``rotor_sim_node`` and ``fault_analyzer_node``; each imports only the core and
  its own package, never the other node package;
* **top**: ``rotorcm.apps`` (CLI, reports, studies, sweep, warm-up), which may import anything.

An arrow is every way a module names another one: ``import x`` and ``from x import y``
(module level and inside functions, relative forms resolved), ``importlib.import_module("x")``
and ``__import__("x")`` with a literal (or the literal head of an f-string), and ``"-m", "x"``
in an argument list (a child ``python -m x``). The test lists every upward or sideways arrow
as ``path:line: layer -> layer (module)``; there is no allow-list.
"""

from __future__ import annotations

import ast
import itertools
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rotorcm", "rotor_sim_node", "fault_analyzer_node")
MIDDLE = ("rotor_sim_node", "fault_analyzer_node")


@dataclass(frozen=True, slots=True)
class Arrow:
    """One module naming another (``line`` is 1-based)."""

    path: str
    line: int
    source: str
    target: str

    def __str__(self) -> str:
        return (f"{self.path}:{self.line}: {layer(self.source)} -> {layer(self.target)} "
                f"({self.target})")


def layer(module: str) -> str | None:
    """``'core'``, ``'apps'``, the node package's name, or None outside the project."""
    top = module.split(".")[0]
    if module == "rotorcm.apps" or module.startswith("rotorcm.apps."):
        return "apps"
    if top == "rotorcm":
        return "core"
    if top in MIDDLE:
        return top
    return None


def allowed(source: str, target: str) -> bool:
    """True when the arrow ``source -> target`` points down or stays in its layer."""
    src, dst = layer(source), layer(target)
    if dst is None or src == dst or src == "apps":
        return True
    return src in MIDDLE and dst == "core"


def _literal_head(node: ast.expr) -> str | None:
    """A string constant, or the constant head of an f-string (``f"pkg.{x}"`` -> ``pkg.``)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if (isinstance(node, ast.JoinedStr) and node.values
            and isinstance(node.values[0], ast.Constant) and isinstance(node.values[0].value, str)):
        return node.values[0].value.rstrip(".")
    return None


def _call_name(node: ast.Call) -> str:
    f = node.func
    if isinstance(f, ast.Attribute):
        return f.attr
    return f.id if isinstance(f, ast.Name) else ""


def arrows(source_text: str, module: str, *, path: str = "<src>",
           is_package: bool = False) -> list[Arrow]:
    """Every module that ``source_text`` (the code of ``module``) names, with its line."""
    tree = ast.parse(source_text, filename=path)
    here = module.split(".") if is_package else module.split(".")[:-1]
    found: list[Arrow] = []

    def add(node: ast.AST, target: str) -> None:
        if target:
            found.append(Arrow(path, getattr(node, "lineno", 0), module, target))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(node, alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            add(node, target)
            if node.module is None or node.level:  # from . import sub: sub may be a module
                for alias in node.names:
                    add(node, f"{target}.{alias.name}")
        elif isinstance(node, ast.Call) and node.args:
            if _call_name(node) in {"import_module", "__import__"}:
                head = _literal_head(node.args[0])
                if head:
                    add(node, head)
        elif isinstance(node, ast.List | ast.Tuple):
            elts = node.elts
            for a, b in itertools.pairwise(elts):
                if _literal_head(a) == "-m" and (head := _literal_head(b)):
                    add(b, head)
    return found


def project_modules() -> list[tuple[Path, str]]:
    """(file, dotted module name) of every module of the three packages."""
    out = []
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = p.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out.append((p, ".".join(parts)))
    return out


def test_every_import_points_down() -> None:
    bad = []
    for p, module in project_modules():
        for a in arrows(p.read_text(encoding="utf-8"), module,
                        path=str(p.relative_to(ROOT)), is_package=p.name == "__init__.py"):
            if not allowed(a.source, a.target):
                bad.append(str(a))
    assert not bad, "imports that point up or sideways:\n" + "\n".join(bad)


def test_the_scan_sees_the_packages() -> None:
    mods = {m for _, m in project_modules()}
    assert {"rotorcm.errors", "rotorcm.apps.cli.main", "rotor_sim_node.node",
            "fault_analyzer_node.analysis"} <= mods
    assert len(mods) > 100


@pytest.mark.parametrize(("src", "target"), [
    ("import rotor_sim_node.params\n", "rotor_sim_node.params"),
    ("def f():\n    from rotor_sim_node import params\n", "rotor_sim_node"),
    ("import importlib\nimportlib.import_module('rotor_sim_node.node')\n", "rotor_sim_node.node"),
    ("from importlib import import_module\nimport_module(f'rotor_sim_node.{x}')\n",
     "rotor_sim_node"),
    ("__import__('rotor_sim_node')\n", "rotor_sim_node"),
    ("cmd = [sys.executable, '-m', 'rotor_sim_node.node', 'x']\n", "rotor_sim_node.node"),
])
def test_a_sideways_arrow_is_found_with_its_line(src: str, target: str) -> None:
    found = [a for a in arrows(src, "fault_analyzer_node.x", path="fault_analyzer_node/x.py")
             if not allowed(a.source, a.target)]
    assert [a.target for a in found] == [target]
    assert str(found[0]).startswith(f"fault_analyzer_node/x.py:{src.count(chr(10))}: "
                                    "fault_analyzer_node -> rotor_sim_node")


def test_upward_arrows_and_relative_imports() -> None:
    src = "from ..apps.cli import main\nfrom . import errors\nimport numpy\n"
    found = arrows(src, "rotorcm.ros.x", is_package=False)
    targets = {a.target for a in found}
    assert "rotorcm.apps.cli" in targets and "rotorcm.ros.errors" in targets
    assert [a.target for a in found if not allowed(a.source, a.target)] == [
        "rotorcm.apps.cli", "rotorcm.apps.cli.main"]
    assert allowed("rotorcm.apps.cli.main", "fault_analyzer_node.node")
    assert allowed("rotor_sim_node.node", "rotorcm.errors")
    assert not allowed("rotorcm.errors", "fault_analyzer_node")
    assert allowed("rotorcm.errors", "numpy")
