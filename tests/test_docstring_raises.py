"""Every documented public function that raises says so in a numpydoc ``Raises`` section.

Only ``raise`` statements in the function's own body count (not in nested functions or
classes); kernels (``_kernels.py``) return status codes and never raise.
"""

from __future__ import annotations

import ast

from rotorcm.paths import repo_root

PACKAGES = ("rotorcm", "rotor_sim_node", "fault_analyzer_node")


def _raises_directly(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    stack: list[ast.AST] = list(fn.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        if isinstance(node, ast.Raise) and node.exc is not None:
            return True
        stack.extend(ast.iter_child_nodes(node))
    return False


def undocumented_raises(source: str) -> list[str]:
    """Names (with line) of public documented functions in ``source`` that raise without a
    ``Raises`` section."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        if node.name.startswith("_") and node.name not in ("__init__", "__post_init__"):
            continue
        doc = ast.get_docstring(node)
        if doc and "Raises" not in doc and _raises_directly(node):
            out.append(f"{node.name} (line {node.lineno})")
    return out


def test_checker_finds_a_missing_raises_section():
    src = ('def f(x):\n    """Doc."""\n    raise ValueError(x)\n\n'
           'def g(x):\n    """Doc.\n\n    Raises\n    ------\n    ValueError\n        x.\n    """\n'
           '    raise ValueError(x)\n\n'
           'def h(x):\n    """Doc."""\n    def inner():\n        raise ValueError(x)\n')
    assert undocumented_raises(src) == ["f (line 1)"]


def test_public_functions_that_raise_document_it():
    root = repo_root()
    missing = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            if path.name == "_kernels.py":
                continue
            rel = path.relative_to(root)
            missing += [f"{rel}: {m}" for m in undocumented_raises(path.read_text("utf-8"))]
    assert not missing, "add a numpydoc Raises section:\n" + "\n".join(missing)
