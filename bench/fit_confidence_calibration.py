"""Fit the analyzer's confidence calibration on randomized draws, judge it on held-out seeds.

Fitting rows are the benchmark's outcomes (:mod:`rotorcm.apps.study.accuracy`, the draw of
``bench/diagnosis_accuracy.py``) with the rule score of every reported hypothesis: drawn here
(``--seed S ... --n N``, a new seed when none is given) or read from saved rows
(``--from-rows FILE ...``: JSON lines of ``bench/diagnosis_accuracy.py --save-rows`` or of
``--save-rows`` here). The hierarchical isotonic maps of
:class:`fault_analyzer_node.calibration.ConfidenceMaps` (pooled; per fault type shrunk to the
pooled; per (type, context group) shrunk to the type) are fitted on them and written with
their provenance to ``fault_analyzer_node/confidence_calibration.json`` (``--out``; an
existing file is replaced only with ``--force``).

The map is judged on seeds it was not fitted on (``--eval-seed E ...`` or ``--eval-rows FILE
...``): for every held-out seed, and for all together, the benchmark's figures with the rule
scores as confidences and with the new map — ECE (equal-width bins, the benchmark's),
confidently wrong (top hypothesis ≥ 0.7 at the wrong location), false alarms (a hypothesis
≥ 0.3 on a healthy run) — the reliability table, and the held-out ECE of every context
grouping (:data:`~fault_analyzer_node.calibration.GROUPINGS`). ``--group-by auto`` (the
default) chooses the grouping and the shrinkage prior by cross-validation on the fitting
draws alone. A seed in both sets is refused.

    .venv/bin/python bench/fit_confidence_calibration.py --n 300 --seed A B --eval-seed C D \\
        --workers 2 --save-rows rows/ --force
    .venv/bin/python bench/fit_confidence_calibration.py --from-rows rows/A.jsonl rows/B.jsonl \\
        --eval-rows rows/C.jsonl rows/D.jsonl --force
"""

from __future__ import annotations

import argparse
import datetime
import functools
import json
import math
import secrets
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from fault_analyzer_node.calibration import (
    DEFAULT_MAP_PATH,
    GROUPINGS,
    CalibrationRow,
    ConfidenceMaps,
    ece_noise_floor,
    expected_calibration_error,
)
from rotorcm.apps.study.accuracy import (
    Outcome,
    calibrated_outcome,
    draw_scenarios,
    outcome_from_record,
    outcome_record,
    run_scenario,
    scenario_context,
    summarize,
)


def calibration_rows(outcomes: list[Outcome]) -> list[CalibrationRow]:
    """Every reported hypothesis of the outcomes that ran: type, rule score, names an injected
    fault type (the benchmark's "right"), context."""
    return [CalibrationRow(t, s, t in o.scenario.faults, scenario_context(o.scenario), rank)
            for o in outcomes if not o.error
            for rank, ((t, _), s) in enumerate(zip(o.calls, o.scores, strict=True))]


def _draw(seeds: list[int], n: int, workers: int, save: Path | None
          ) -> dict[int | str, list[Outcome]]:
    """Run ``n`` scenarios of each seed (rule scores kept), rows saved per seed."""
    out: dict[int | str, list[Outcome]] = {}
    run = functools.partial(run_scenario, calibrated=False)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for sd in seeds:
            out[sd] = list(pool.map(run, draw_scenarios(sd, n), chunksize=1))
            print(f"  seed {sd}: {n} scenarios, {time.perf_counter() - t0:.0f} s",
                  file=sys.stderr, flush=True)
            if save is not None:
                save.mkdir(parents=True, exist_ok=True)
                (save / f"{sd}.jsonl").write_text(
                    "".join(json.dumps(outcome_record(o)) + "\n" for o in out[sd]),
                    encoding="utf-8")
    return out


def _read(files: list[Path]) -> dict[int | str, list[Outcome]]:
    """Outcomes per rows file (JSON lines of :func:`outcome_record`), keyed by the seed of
    the draw: the records' ``seed`` when they carry one, else the file's name when it is a
    number (``<seed>.jsonl``, as ``--save-rows`` writes), else the path."""
    out: dict[int | str, list[Outcome]] = {}
    for f in files:
        recs = [json.loads(ln) for ln in f.read_text(encoding="utf-8").splitlines()
                if ln.strip()]
        seeds = {r["seed"] for r in recs if "seed" in r}
        key: int | str = (seeds.pop() if len(seeds) == 1 else
                          int(f.stem) if f.stem.isdigit() else str(f))
        if key in out:
            raise SystemExit(f"ERROR: two rows files of the same draw ({key}): {f}")
        out[key] = [outcome_from_record(r) for r in recs]
    return out


#: priors (hypotheses) and smallest cells the automatic choice tries beside the options
PRIORS = (20.0, 60.0, 150.0)
MIN_TYPES = (20, 40)
#: how many groups a grouping adds (the one-standard-error rule prefers fewer)
GROUP_COMPLEXITY = {"none": 0, "rank+baseline": 2}


def _choose(fit_sets: dict[int | str, list[Outcome]], min_block: int, min_type: int,
            prior: float) -> tuple[str, float, int]:
    """Grouping, prior and smallest cell by the ECE + confidently wrong of maps fitted
    without the draws they are judged on: leave one fitting seed out (five folds of the
    scenarios when there are fewer than three seeds), the simplest option within the ECE's
    sampling spread of the best (the one-standard-error rule); the held-out seeds are never
    looked at."""
    sets = list(fit_sets.values())
    if len(sets) < 3:
        flat = [o for v in sets for o in v]
        sets = [flat[k::5] for k in range(5)]
    print("cross-validated on the fitting draws (group_by, prior, min_type: ece, "
          "confidently wrong):")
    tried: list[tuple[float, str, float, int]] = []
    spread = 0.0
    for g in sorted(GROUPINGS):
        for p in sorted({prior, *PRIORS}):
            for mt in sorted({min_type, *(x for x in MIN_TYPES if x >= min_block)}):
                judged: list[Outcome] = []
                for k, held in enumerate(sets):
                    train = calibration_rows([o for j, v in enumerate(sets) if j != k
                                              for o in v])
                    if len(train) < 2 * min_block:
                        continue
                    m = ConfidenceMaps.fit(train, group_by=g, min_block=min_block,
                                           min_type=mt, prior=p)
                    judged += [calibrated_outcome(o, m) for o in held]
                if not judged:
                    continue
                fig = summarize(judged)[1]
                tried.append((fig["ece"] + fig["confidently_wrong"], g, p, mt))
                spread = max(spread, ece_noise_floor(
                    [c for o in judged if not o.error for _, c in o.calls], draws=50)[1])
                print(f"  {g:14s} {p:5.0f} {mt:3d}: {fig['ece']:.3f}, "
                      f"{fig['confidently_wrong']:.3f}")
    if not tried:
        return "none", prior, min_type
    # one-standard-error rule: the simplest option within the ECE's sampling spread of the
    # best (fewer groups, then more shrinkage, then larger cells), not the noisiest winner
    best = min(c for c, *_ in tried)
    near = [t for t in tried if t[0] <= best + spread]
    _, g, p, mt = min(near, key=lambda t: (GROUP_COMPLEXITY.get(t[1], 1), -t[2], -t[3], t[0]))
    print(f"  best {best:.3f}; within its sampling spread {spread:.3f} the simplest: "
          f"group_by {g}, prior {p:.0f}, min_type {mt}")
    return g, p, mt


def _figures(outs: list[Outcome], maps: ConfidenceMaps | None) -> dict[str, float]:
    return summarize([calibrated_outcome(o, maps) for o in outs])[1]


def _line(name: str, fig: dict[str, float]) -> str:
    return (f"  {name:34s} ece {fig['ece']:.3f}  confidently_wrong "
            f"{fig['confidently_wrong']:.3f}  false_alarm {fig['false_alarm']:.3f}")


def main(argv: list[str] | None = None) -> int:
    """Fit, judge and write the map; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=300, help="scenarios per drawn seed (default 300)")
    ap.add_argument("--seed", type=int, nargs="+", default=None,
                    help="seeds of the fitting draws (default: one new seed)")
    ap.add_argument("--eval-seed", type=int, nargs="+", default=[],
                    help="held-out seeds to judge the map on (never fitted on)")
    ap.add_argument("--from-rows", type=Path, nargs="+", default=None,
                    help="fit on saved rows (JSON lines) instead of drawing")
    ap.add_argument("--eval-rows", type=Path, nargs="+", default=[],
                    help="held-out saved rows to judge the map on")
    ap.add_argument("--save-rows", type=Path, default=None,
                    help="directory to save the drawn rows in (<seed>.jsonl)")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--min-block", type=int, default=20,
                    help="fewest hypotheses per isotonic block (default 20)")
    ap.add_argument("--min-type", type=int, default=40,
                    help="fewest hypotheses of a type / (type, group) for a map of its own "
                         "(default 40)")
    ap.add_argument("--prior", type=float, default=40.0,
                    help="strength of the parent map in hypotheses (shrinkage, default 40)")
    ap.add_argument("--group-by", choices=["auto", *sorted(GROUPINGS)], default="auto",
                    help="grouping of the (type, group) maps; auto (default): the grouping, "
                         "--prior and --min-type of the lowest cross-validated ECE + "
                         "confidently wrong "
                         "on the fitting draws alone (leave one seed out)")
    ap.add_argument("--out", type=Path, default=DEFAULT_MAP_PATH, help="map file to write")
    ap.add_argument("--force", action="store_true", help="replace an existing --out")
    ap.add_argument("--dry-run", action="store_true", help="judge only, write no map")
    ap.add_argument("--note", default="",
                    help="provenance note (e.g. the commit the saved rows were drawn at)")
    args = ap.parse_args(argv)
    if args.n < 1 or args.workers < 1 or args.min_block < 1:
        ap.error("--n, --workers and --min-block must be >= 1")
    if args.out.exists() and not (args.force or args.dry_run):
        ap.error(f"{args.out} exists; give --force to replace it (or --dry-run)")
    if args.from_rows is not None and args.seed is not None:
        ap.error("give --seed (draw) or --from-rows (saved rows), not both")
    t0 = time.perf_counter()
    if args.from_rows is not None:
        fit_sets = _read(args.from_rows)
        fit_seeds: list = list(fit_sets)
    else:
        seeds = args.seed if args.seed is not None else [secrets.randbelow(2**31)]
        overlap = set(seeds) & set(args.eval_seed)
        if overlap:
            ap.error(f"seeds {sorted(overlap)} are both fitted on and held out")
        print(f"fit seeds: {' '.join(map(str, seeds))}  (repeat with --seed "
              f"{' '.join(map(str, seeds))})", flush=True)
        fit_sets = dict(_draw(seeds, args.n, args.workers, args.save_rows))
        fit_seeds = list(seeds)
    eval_sets: dict[int | str, list[Outcome]] = _read(args.eval_rows) if args.eval_rows else {}
    if args.eval_seed:
        print(f"held-out seeds: {' '.join(map(str, args.eval_seed))}", flush=True)
        eval_sets.update(_draw(args.eval_seed, args.n, args.workers, args.save_rows))
    if set(fit_sets) & set(eval_sets):
        ap.error(f"draws {sorted(map(str, set(fit_sets) & set(eval_sets)))} are both fitted "
                 "on and held out")
    fit_outs = [o for v in fit_sets.values() for o in v]
    rows = calibration_rows(fit_outs)
    failed = sum(bool(o.error) for o in fit_outs)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=False,
                                cwd=Path(__file__).parent).stdout.strip()
    except OSError:
        commit = ""
    if len(rows) < 2 * args.min_block:
        print(f"ERROR: {len(rows)} hypotheses to fit on; need at least {2 * args.min_block} "
              "(draw more scenarios)", file=sys.stderr)
        return 1
    group_by, prior, min_type = args.group_by, args.prior, args.min_type
    if group_by == "auto":
        group_by, prior, min_type = _choose(fit_sets, args.min_block, args.min_type,
                                            args.prior)
    options = {"min_block": args.min_block, "min_type": min_type, "prior": prior}
    maps = ConfidenceMaps.fit(rows, group_by=group_by, **options, provenance={
        "script": "bench/fit_confidence_calibration.py", "seed": fit_seeds,
        "scenarios": len(fit_outs), "failed": failed, "hypotheses": len(rows),
        "right": sum(r.right for r in rows), **options, "group_by": group_by,
        "chosen_by": ("cross-validation on the fitting draws" if args.group_by == "auto"
                      else "--group-by"),
        "held_out": list(eval_sets), "from_rows": args.from_rows is not None,
        "method": "isotonic regression (PAV) of 'names an injected fault' on the rule score; "
                  "pooled map Laplace-smoothed; without a grouping a type with >= min_type "
                  "hypotheses gets its own fit shrunk to the pooled map with weight "
                  "n/(n+prior); with one, pooled -> group -> (type, group), each shrunk to its "
                  "parent the same way",
        "note": args.note,
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%MZ"),
        "commit": commit})
    types = Counter(r.fault_type for r in rows)
    raw = expected_calibration_error([r.score for r in rows], [r.right for r in rows])
    print(f"{len(rows)} hypotheses ({sum(r.right for r in rows)} right) of {len(fit_outs)} "
          f"scenarios ({failed} failed), {time.perf_counter() - t0:.0f} s; in-sample ECE: "
          f"scores {raw:.3f}, maps {maps.expected_calibration_error(rows):.3f}")
    for name, m in [("pooled", maps.pooled), *sorted(maps.by_type.items()),
                    *sorted(maps.by_group.items())]:
        n = m.provenance.get("hypotheses", len(rows) if name == "pooled" else types[name])
        print(f"  {name} ({n} hypotheses): " + ", ".join(
            f"{s:.2f}->{c:.2f}" for s, c in zip(m.scores, m.confidences, strict=True)))
    if eval_sets:
        print("held out (never fitted on): rule scores as confidences vs the new map")
        all_eval = [o for v in eval_sets.values() for o in v]
        for key, outs in [*eval_sets.items(), ("all held out", all_eval)]:
            print(_line(f"{key} ({len(outs)}) scores", _figures(outs, None)))
            print(_line(f"{key} ({len(outs)}) map", _figures(outs, maps)))
        print("held-out ECE of each context grouping (same data, same options):")
        for g in sorted(GROUPINGS):
            alt = ConfidenceMaps.fit(rows, group_by=g, **options)
            print(f"  group_by {g:14s} ece {_figures(all_eval, alt)['ece']:.3f}"
                  + ("   <- written" if g == group_by else ""))
        lines, fig = summarize([calibrated_outcome(o, maps) for o in all_eval])
        i = next(k for k, ln in enumerate(lines) if ln.startswith("reliability"))
        table = [lines[i]]
        for ln in lines[i + 1:]:
            if not ln.startswith("  ["):
                break
            table.append(ln)
        print("held out, new map: " + "\n".join(table))
        conf = [c for o in all_eval if not o.error
                for _, c in calibrated_outcome(o, maps).calls]
        floor, spread = ece_noise_floor(conf)
        print(f"a perfectly calibrated map at these {len(conf)} confidences would score ECE "
              f"{floor:.3f} ± {spread:.3f} (sampling noise of the binned ECE)")
        print(f"held_out_ece: {fig['ece']:.3f} confidently_wrong: "
              f"{fig['confidently_wrong']:.3f} false_alarm: {fig['false_alarm']:.3f}")
    if args.dry_run:
        print("dry run: no map written")
        return 0
    args.out.write_text(json.dumps(maps.as_json(), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}  ({time.perf_counter() - t0:.0f} s)")
    return 0 if math.isfinite(maps.pooled(1.0)) else 1


if __name__ == "__main__":
    sys.exit(main())
