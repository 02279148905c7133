"""Fit the analyzer's confidence calibration on randomized draws of its own seed.

Runs ``--n`` scenarios of :mod:`rotorcm.apps.study.accuracy` (the benchmark's draw, a seed of
its own, printed first) with the calibration switched off, collects every reported
hypothesis as (type, rule score, names an injected fault type) and fits the monotone
isotonic maps of :class:`fault_analyzer_node.calibration.ConfidenceMaps`. The map is written with
its provenance (seed, draws, date, commit, method) — one map per fault type with enough
data, a pooled one for the rest — to
``fault_analyzer_node/confidence_calibration.json`` (``--out``). Evaluate it only on fresh
seeds of ``bench/diagnosis_accuracy.py``, never on the seed it was fitted on.

    .venv/bin/python bench/fit_confidence_calibration.py [--n 240] [--seed S] [--workers 1]
"""

from __future__ import annotations

import argparse
import datetime
import functools
import json
import secrets
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from fault_analyzer_node.calibration import DEFAULT_MAP_PATH, ConfidenceCalibration, ConfidenceMaps
from rotorcm.apps.study.accuracy import draw_scenarios, run_scenario


def main(argv: list[str] | None = None) -> int:
    """Fit and write the map; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=240, help="scenarios to draw (default 240)")
    ap.add_argument("--seed", type=int, nargs="+", default=None,
                    help="seed of the draw (default: new); with --from-rows the seeds of the "
                         "runs that wrote the rows, in order")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--min-block", type=int, default=20,
                    help="fewest hypotheses per isotonic block (default 20)")
    ap.add_argument("--out", type=Path, default=DEFAULT_MAP_PATH, help="map file to write")
    ap.add_argument("--rows", type=Path, default=None,
                    help="also write the fitted (type, score, right) rows here")
    ap.add_argument("--from-rows", type=Path, nargs="+", default=None,
                    help="refit from the rows runs of this script wrote with --rows (give "
                         "those runs' --seed values and --n: they are the provenance)")
    args = ap.parse_args(argv)
    seeds = args.seed if args.seed is not None else [secrets.randbelow(2**31)]
    seed = seeds[0] if len(seeds) == 1 else seeds
    print(f"seed: {seed}  (repeat with --seed {' '.join(map(str, seeds))})", flush=True)
    t0 = time.perf_counter()
    if args.from_rows is not None:
        if args.seed is None or len(args.seed) != len(args.from_rows):
            ap.error("--from-rows needs the --seed of each run that wrote the rows (and --n)")
        rows = [tuple(r) for f in args.from_rows
                for r in json.loads(f.read_text(encoding="utf-8"))]
        failed = None
    else:
        run = functools.partial(run_scenario, calibrated=False)
        with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
            draws = [sc for sd in seeds for sc in draw_scenarios(sd, args.n)]  # n per seed
            outcomes = list(pool.map(run, draws, chunksize=1))
        rows = [(t, c, t in o.scenario.faults) for o in outcomes if not o.error
                for t, c in o.calls]
        failed = sum(bool(o.error) for o in outcomes)
    types, scores, right = [r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows]
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=False,
                                cwd=Path(__file__).parent).stdout.strip()
    except OSError:
        commit = ""
    cal = ConfidenceMaps.fit(
        types, scores, right, min_block=args.min_block,
        provenance={
            "script": "bench/fit_confidence_calibration.py", "seed": seed,
            "scenarios": args.n * len(seeds),
            "failed": failed, "hypotheses": len(rows),
            "refit_from_rows": args.from_rows is not None,
            "right": sum(right), "min_block": args.min_block,
            "method": "isotonic regression (PAV) of 'names an injected fault' on the rule "
                      "score, Laplace-smoothed blocks; one map per fault type with at least "
                      "2 x min_block hypotheses, the pooled map for the others",
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%MZ"),
            "commit": commit})
    raw_ece = ConfidenceCalibration((0.0, 1.0), (0.0, 1.0)).expected_calibration_error(
        scores, right)
    print(f"{len(rows)} hypotheses of {args.n * len(seeds)} scenarios, "
          f"{time.perf_counter() - t0:.0f} s; "
          f"in-sample ECE: scores {raw_ece:.3f}, pooled map "
          f"{cal.pooled.expected_calibration_error(scores, right):.3f}, per-type maps "
          f"{cal.expected_calibration_error(types, scores, right):.3f}")
    for name, m in [("pooled", cal.pooled), *sorted(cal.by_type.items())]:
        n = (sum(t == name for t in types) if name != "pooled"
             else sum(t not in cal.by_type for t in types))
        print(f"  {name} ({n} hypotheses): " + ", ".join(
            f"{s:.2f}->{c:.2f}" for s, c in zip(m.scores, m.confidences, strict=True)))
    if args.rows is not None:  # the fitted data, for the record: (type, score, right)
        args.rows.write_text(json.dumps(rows), encoding="utf-8")
    args.out.write_text(json.dumps(cal.as_json(), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
