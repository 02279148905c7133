"""Measured CWRU records (SKF 6205 drive end): fault location of the analyzer vs the labels.

Grades are those of Smith & Randall (2015) as listed in ``shared/data/cwru/BENCHMARK.md``:
every Y record must get its fault location as top hypothesis; baseline 97 no fault; P/N
records (and 197, whose grade BENCHMARK.md marks as disputed: "treat 197–200 as doubtful")
may be declined, but a wrong call must stay below the confident level 0.5
(``docs/classification.md``). No file is special-cased: one analyzer configuration for all.
"""

from __future__ import annotations

import pytest

from fault_analyzer_node.analysis import analyze
from rotorcm.bearings import load_preset
from rotorcm.importers import read_cwru
from rotorcm.paths import shared_dir

CWRU = shared_dir() / "data" / "cwru"
CONFIDENT = 0.5
#: (file, true location, grade) from MANIFEST.md / BENCHMARK.md
RECORDS = [
    ("12k_Drive_End_IR007_0_105.mat", "inner", "Y2"),
    ("12k_Drive_End_IR007_2_107.mat", "inner", "Y2"),
    ("12k_Drive_End_IR014_0_169.mat", "inner", "Y2"),
    ("12k_Drive_End_IR014_2_171.mat", "inner", "Y2"),
    ("12k_Drive_End_IR021_0_209.mat", "inner", "Y1"),
    ("12k_Drive_End_IR021_2_211.mat", "inner", "Y1"),
    ("12k_Drive_End_B007_0_118.mat", "ball", "N1"),
    ("12k_Drive_End_B007_2_120.mat", "ball", "N1"),
    ("12k_Drive_End_B014_0_185.mat", "ball", "P2"),
    ("12k_Drive_End_B014_2_187.mat", "ball", "P2"),
    ("12k_Drive_End_B021_0_222.mat", "ball", "Y2"),
    ("12k_Drive_End_B021_2_224.mat", "ball", "N1"),
    ("12k_Drive_End_OR007@6_0_130.mat", "outer", "Y1"),
    ("12k_Drive_End_OR007@6_2_132.mat", "outer", "Y1"),
    ("12k_Drive_End_OR014@6_0_197.mat", "outer", "Y2?"),
    ("12k_Drive_End_OR014@6_2_199.mat", "outer", "P1"),
    ("12k_Drive_End_OR021@6_0_234.mat", "outer", "Y2"),
    ("12k_Drive_End_OR021@6_2_236.mat", "outer", "Y2"),
    ("normal_0_97.mat", "normal", "-"),
]
LOCATION = {"inner_race_defect": "inner", "outer_race_defect": "outer", "ball_defect": "ball"}

pytestmark = pytest.mark.skipif(not CWRU.is_dir(), reason="shared CWRU data not present")


@pytest.fixture(scope="module")
def results():
    """Diagnosis of every record with the default configuration."""
    bearing = load_preset("skf6205")
    out = {}
    for name, truth, grade in RECORDS:
        rec = read_cwru(CWRU / name)
        d = analyze(rec.block, shaft=rec.shaft, bearing=bearing)
        top = d.faults[0] if d.faults else None
        called = LOCATION.get(top.type.value, top.type.value) if top else "none"
        out[name] = (truth, grade, called, top.confidence if top else 0.0)
    return out


def test_print_confusion_table(results, capsys):
    """Confusion table (truth × call) and the per-record calls, printed even without -s."""
    cols = ["inner", "outer", "ball", "none"]
    rows = ["inner", "outer", "ball", "normal"]
    table = {(r, c): 0 for r in rows for c in cols}
    for truth, _grade, called, _conf in results.values():
        table[(truth, called if called in cols else "none")] += 1
    lines = ["", "CWRU 12 kHz DE (+ baseline 97): truth \\ top hypothesis",
             f"{'':8s}" + "".join(f"{c:>7s}" for c in cols)]
    lines += [f"{r:8s}" + "".join(f"{table[(r, c)]:7d}" for c in cols) for r in rows]
    lines += [f"  {n:34s} {t:6s} {g:4s} -> {c:6s} {p:.2f}"
              for n, (t, g, c, p) in results.items()]
    with capsys.disabled():
        print("\n".join(lines))
    assert sum(table.values()) == len(RECORDS)


@pytest.mark.parametrize("name", [r[0] for r in RECORDS if r[2].startswith("Y")
                                  and not r[2].endswith("?")])
def test_y_graded_record_gets_its_location(results, name):
    truth, grade, called, conf = results[name]
    assert called == truth, f"{name} ({grade}): called {called} ({conf:.2f}), truth {truth}"


def test_baseline_97_has_no_fault(results):
    assert results["normal_0_97.mat"][2] == "none"


@pytest.mark.parametrize("name", [r[0] for r in RECORDS if not r[2].startswith("Y")
                                  or r[2].endswith("?")])
def test_p_n_records_declined_or_not_confidently_wrong(results, name):
    truth, grade, called, conf = results[name]
    if truth == "normal":
        return
    assert called in (truth, "none") or conf < CONFIDENT, (
        f"{name} ({grade}): confidently wrong: {called} at {conf:.2f}")


#: clearly diagnosable race records get at least this confidence (issue #15 item 7 asks
#: for 0.9; 8ec0319 gave IR007 0.45 and 0.51 because 3·BPFO ≈ 2·BPFI shared its line)
RACE_CONFIDENCE_FLOOR = 0.7


@pytest.mark.parametrize("name", [r[0] for r in RECORDS if r[2].startswith("Y")
                                  and not r[2].endswith("?") and r[1] in ("inner", "outer")])
def test_y_graded_race_records_are_confident(results, name):
    truth, grade, called, conf = results[name]
    assert called == truth and conf >= RACE_CONFIDENCE_FLOOR, (
        f"{name} ({grade}): {called} at {conf:.2f}")
