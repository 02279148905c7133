"""The repository explains itself: no file cites the physics notes outside the checkout, and
every citation of ``docs/model.md`` names a section, equation or check that exists there.

Test data may still live beside the checkout (``rotorcm.paths.shared_dir()``); what may not
is a *citation* that sends a reader to a file a clone does not have.
"""

from __future__ import annotations

import re
import subprocess

import pytest

from rotorcm.paths import repo_root

ROOT = repo_root()
MANUAL = ROOT / "docs" / "model.md"
#: citations of the notes the manual replaced (built by concatenation so this file is clean)
FORBIDDEN = ("SPEC" + ".md", "../shared/" + "physics", "shared/" + "physics/")
_CITE = re.compile(r"docs/model\.md`{0,2}")
_SECTION = re.compile(r"§\s*(\d+(?:\.\d+)?)(?:\s*[–-]\s*(\d+(?:\.\d+)?))?")
_EQ = re.compile(r"\beqs?\.\s*\(?(\d+[ab]?)\)?(?:\s*(?:[–/-]|and)\s*\(?(\d+[ab]?)\)?)?")
_CHECK = re.compile(r"§\s*8\s+checks?\s+(\d+)(?:\s*(?:[–-]|and)\s*(\d+))?")


def _tracked_text_files() -> list[tuple[str, str]]:
    try:
        names = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True,
                               text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    out = []
    for name in names:
        path = ROOT / name
        if not path.is_file():
            continue
        try:
            out.append((name, path.read_text(encoding="utf-8")))
        except UnicodeDecodeError:
            continue
    return out


def _manual_index() -> tuple[set[str], set[str], set[int]]:
    text = MANUAL.read_text(encoding="utf-8")
    sections = set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", text, flags=re.M))
    equations = set(re.findall(r"\((\d+[ab]?)\)\s*$", text, flags=re.M))
    for n in re.findall(r"\((\d+)[ab]\)\s*$", text, flags=re.M):
        equations.add(n)  # "eq. (5)" names the pair 5a/5b
    body8 = text.split("\n## 8.", 1)[1].split("\n## 9.", 1)[0]
    checks = {int(n) for n in re.findall(r"^\| (\d+) \|", body8, flags=re.M)}
    return sections, equations, checks


def _citations(text: str) -> list[str]:
    """Text from each ``docs/model.md`` mention to the end of its line."""
    return [text[m.end():].split("\n", 1)[0] for m in _CITE.finditer(text)]


def test_manual_exists_with_numbered_sections():
    sections, equations, checks = _manual_index()
    assert {"1", "1.3", "1.4", "2.2", "3.1", "3.2", "5", "6.4", "7.1", "8", "9"} <= sections
    assert {"1", "2", "3", "4", "5a", "5b", "6", "7", "8", "9", "11", "12", "13", "14"} <= equations
    assert checks == set(range(1, 31))


def test_no_file_cites_the_notes_outside_the_repository():
    hits = [f"{name}:{i + 1}: {line.strip()[:80]}"
            for name, text in _tracked_text_files() if name != "tests/test_self_contained.py"
            for i, line in enumerate(text.splitlines()) if any(f in line for f in FORBIDDEN)]
    assert not hits, "citations outside the repository (point them at docs/model.md):\n" + \
        "\n".join(hits)


def test_every_manual_citation_names_an_existing_section():
    sections, equations, checks = _manual_index()
    bad = []
    n_cites = 0
    for name, text in _tracked_text_files():
        if name in ("docs/model.md", "tests/test_self_contained.py"):
            continue
        for tail in _citations(text):
            n_cites += 1
            for m in _SECTION.finditer(tail):
                for sec in filter(None, m.groups()):
                    if sec not in sections:
                        bad.append(f"{name}: §{sec} in {tail.strip()[:60]!r}")
            for m in _EQ.finditer(tail):
                for eq in filter(None, m.groups()):
                    if eq not in equations:
                        bad.append(f"{name}: eq. ({eq}) in {tail.strip()[:60]!r}")
            for m in _CHECK.finditer(tail):
                for c in filter(None, m.groups()):
                    if int(c) not in checks:
                        bad.append(f"{name}: check {c} in {tail.strip()[:60]!r}")
    assert n_cites > 100  # the citations were found at all
    assert not bad, "docs/model.md citations of missing sections:\n" + "\n".join(bad)


def test_citation_parser_rejects_a_missing_section():
    """The checker itself: a made-up section, equation and check are reported."""
    sections, equations, checks = _manual_index()
    (tail,) = _citations("see docs/model.md §12.7, eq. (99), §8 check 31")
    assert next(_SECTION.finditer(tail)).group(1) not in sections
    assert next(_EQ.finditer(tail)).group(1) not in equations
    assert int(next(_CHECK.finditer(tail)).group(1)) not in checks
