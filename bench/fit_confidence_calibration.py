"""Fit the analyzer's confidence calibration on randomized draws of its own seed.

Runs ``--n`` scenarios of :mod:`rotorcm.apps.study.accuracy` (the benchmark's draw, a seed of
its own, printed first) with the calibration switched off, collects every reported
hypothesis as (rule score, names an injected fault type) and fits the monotone isotonic map
of :class:`fault_analyzer_node.calibration.ConfidenceCalibration`. The map is written with
its provenance (seed, draws, date, commit, method) to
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

from fault_analyzer_node.calibration import DEFAULT_MAP_PATH, ConfidenceCalibration
from rotorcm.apps.study.accuracy import draw_scenarios, run_scenario


def main(argv: list[str] | None = None) -> int:
    """Fit and write the map; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=240, help="scenarios to draw (default 240)")
    ap.add_argument("--seed", type=int, default=None, help="seed of the draw (default: new)")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--min-block", type=int, default=20,
                    help="fewest hypotheses per isotonic block (default 20)")
    ap.add_argument("--out", type=Path, default=DEFAULT_MAP_PATH, help="map file to write")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else secrets.randbelow(2**31)
    print(f"seed: {seed}  (repeat with --seed {seed})", flush=True)
    t0 = time.perf_counter()
    run = functools.partial(run_scenario, calibrated=False)
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        outcomes = list(pool.map(run, draw_scenarios(seed, args.n), chunksize=1))
    pairs = [(c, t in o.scenario.faults) for o in outcomes if not o.error for t, c in o.calls]
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=False,
                                cwd=Path(__file__).parent).stdout.strip()
    except OSError:
        commit = ""
    cal = ConfidenceCalibration.fit(
        [p[0] for p in pairs], [p[1] for p in pairs], min_block=args.min_block,
        provenance={
            "script": "bench/fit_confidence_calibration.py", "seed": seed, "scenarios": args.n,
            "failed": sum(bool(o.error) for o in outcomes), "hypotheses": len(pairs),
            "right": sum(p[1] for p in pairs), "min_block": args.min_block,
            "method": "isotonic regression (PAV) of 'names an injected fault' on the rule "
                      "score, Laplace-smoothed blocks",
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%MZ"),
            "commit": commit})
    raw_ece = ConfidenceCalibration((0.0, 1.0), (0.0, 1.0)).expected_calibration_error(
        [p[0] for p in pairs], [p[1] for p in pairs])
    print(f"{len(pairs)} hypotheses of {args.n} scenarios, {time.perf_counter() - t0:.0f} s; "
          f"in-sample ECE: scores {raw_ece:.3f}, calibrated "
          f"{cal.expected_calibration_error([p[0] for p in pairs], [p[1] for p in pairs]):.3f}")
    for s, c in zip(cal.scores, cal.confidences, strict=True):
        print(f"  score {s:.3f} -> confidence {c:.3f}")
    args.out.write_text(json.dumps(cal.as_json(), indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
