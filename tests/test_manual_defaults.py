"""docs/model.md states the code's defaults: every parameter-table row that names a flat key
(``code key`` column) shows that key's default, and every key has a row.

Ball-bearing rotor: §3.1–3.3 against ``rotor_sim_node.params.describe_params()`` (JIS 6306
preset); gas journal model: §6.7 against ``GasJournalParams()``.
"""

from __future__ import annotations

import fnmatch
import math
import re
from dataclasses import fields
from enum import Enum

import pytest

from rotor_sim_node.gas_journal.params import GasJournalParams
from rotor_sim_node.params import describe_params
from rotorcm.paths import repo_root

TEXT = (repo_root() / "docs" / "model.md").read_text(encoding="utf-8")


def _section(head: str, stop: str) -> str:
    return TEXT.split(head, 1)[1].split(stop, 1)[0]


def _value(cell: str) -> object:
    """First value of a default cell: true/false, `enum`, ±π/k or a number."""
    c = cell.strip().replace("−", "-")
    if m := re.match(r"`?(true|false)`?", c):
        return m.group(1) == "true"
    if m := re.match(r"`([a-z_]+)`", c):
        return m.group(1)
    if m := re.match(r"(-?)π/(\d+)", c):
        return (-1.0 if m.group(1) else 1.0) * math.pi / int(m.group(2))
    if m := re.match(r"-?\d+(\.\d+)?(e-?\d+)?", c):
        return float(m.group(0))
    return None


def _rows(body: str) -> list[tuple[list[str], str]]:
    out = []
    for line in body.splitlines():
        cells = [c.strip() for c in line.split("|")[1:-1]]
        if len(cells) >= 3:
            keys = re.findall(r"`([a-z0-9_*]+)`", cells[1])
            if keys:
                out.append((keys, cells[2]))
    return out


def _same(doc: object, code: object) -> bool:
    if isinstance(code, (bool, str)):
        return doc == code
    return doc is not None and not isinstance(doc, (bool, str)) and math.isclose(
        float(doc), float(code), rel_tol=2e-3, abs_tol=1e-15)


def _ball() -> dict[str, object]:
    return {i.key: i.default for i in describe_params()}


def _gas() -> dict[str, object]:
    p = GasJournalParams()
    return {f.name: (v.value if isinstance(v := getattr(p, f.name), Enum) else v)
            for f in fields(p)}


CASES = {"ball": (_ball, _section("\n## 3.", "\n## 4.")),
         "gas": (_gas, _section("\n### 6.7", "\n### 6.8"))}


@pytest.mark.parametrize("model", CASES)
def test_tables_show_the_code_defaults(model):
    defaults_of, body = CASES[model]
    defaults = defaults_of()
    wrong, covered = [], set()
    for keys, cell in _rows(body):
        matched = [k for pat in keys for k in fnmatch.filter(defaults, pat)]
        covered.update(matched)
        if len(keys) != 1:
            continue
        wrong += [f"{k}: manual {cell!r}, code {defaults[k]!r}" for k in matched
                  if not _same(_value(cell), defaults[k])]
    assert not wrong, "\n".join(wrong)
    missing = sorted(set(defaults) - covered)
    assert not missing, f"keys without a row in docs/model.md: {missing}"


def test_value_parser():
    assert _value("−π/2 (bottom)") == pytest.approx(-math.pi / 2)
    assert _value("`co_rotating`") == "co_rotating"
    assert _value("13.34e9") == 13.34e9 and _value("true") is True
    assert not _same(_value("20e-6"), 10e-6)
