"""Randomized diagnosis-accuracy benchmark over the whole operating envelope.

Draws ``--n`` scenarios (default 300) with a fresh seed, printed first (``--seed`` repeats a
run): three bearing geometries, 600–6000 rpm, nominal gaps 5–25 µm, healthy runs with a
residual unbalance of 0–10 µm, every fault type from barely visible to severe, unbalance plus
a bearing fault, 0–5 % sensor noise, the sensor sets displacement / +velocity /
+acceleration, with and without a healthy baseline and journal probes
(:mod:`rotorcm.apps.study.accuracy`). Prints the declinable scenarios apart, the confusion matrix,
the accuracy per size decile and per condition, the reliability table and the wrong calls;
the last line is

    type_accuracy: X location_accuracy: Y confidently_wrong: Z false_alarm: W ece: V

(type and location accuracy over the upper 80 % of each size range, healthy runs included;
the confidences are the analyzer's default, the calibrated map of
``fault_analyzer_node/confidence_calibration.json``; a line before prints the figures with
the rule scores as confidences). ``--save-rows FILE`` keeps every outcome with its rule
scores for ``bench/fit_confidence_calibration.py --from-rows / --eval-rows``.

    .venv/bin/python bench/diagnosis_accuracy.py [--n 300] [--seed S] [--workers 2]
        [--save-rows rows.jsonl]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import secrets
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from fault_analyzer_node.calibration import ece_noise_floor
from rotorcm.apps.study.accuracy import (
    calibrated_outcome,
    draw_scenarios,
    outcome_record,
    run_scenario,
    summarize,
)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=300, help="scenarios to draw (default 300)")
    ap.add_argument("--seed", type=int, default=None, help="seed of the draw (default: new)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="processes (default: all cores)")
    ap.add_argument("--sample-rate", type=float, default=20000.0, help="sensor rate (Hz)")
    ap.add_argument("--save-rows", type=Path, default=None,
                    help="write every outcome (with its rule scores) as JSON lines to this "
                         "new file: fitting or held-out rows of "
                         "bench/fit_confidence_calibration.py")
    args = ap.parse_args(argv)
    if args.save_rows is not None and args.save_rows.exists():
        ap.error(f"{args.save_rows} exists; the benchmark never replaces a file")
    seed = args.seed if args.seed is not None else secrets.randbelow(2**31)
    print(f"seed: {seed}  (repeat with --seed {seed})", flush=True)
    scenarios = draw_scenarios(seed, args.n)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        outcomes = []
        run = functools.partial(run_scenario, sample_rate_hz=args.sample_rate)
        for i, o in enumerate(pool.map(run, scenarios, chunksize=1), 1):
            outcomes.append(o)
            if i % 25 == 0:
                print(f"  {i}/{len(scenarios)} scenarios, {time.perf_counter() - t0:.0f} s",
                      file=sys.stderr, flush=True)
    if args.save_rows is not None:
        args.save_rows.write_text("".join(json.dumps(outcome_record(o)) + "\n"
                                          for o in outcomes), encoding="utf-8")
        print(f"rows written to {args.save_rows}")
    # the analyzer's default confidences are the calibrated ones (the shipped map); the
    # rules' scores as confidences, for comparison (applied after: the map is monotone)
    _, raw = summarize([calibrated_outcome(o, None) for o in outcomes])
    print(f"with the rule scores as confidences (AnalyzerConfig(calibration=None)): "
          f"confidently_wrong: {raw['confidently_wrong']:.3f} "
          f"false_alarm: {raw['false_alarm']:.3f} ece: {raw['ece']:.3f}")
    basis = Counter(o.confidence_basis.split(" (")[0] for o in outcomes if not o.error)
    print("confidences reported (the analyzer's default): "
          + ", ".join(f"{k} {v}" for k, v in basis.most_common()))
    conf = [c for o in outcomes if not o.error for _, c in o.calls]
    floor, spread = ece_noise_floor(conf)
    print(f"ECE sampling noise: a perfectly calibrated analyzer at these {len(conf)} "
          f"confidences would score {floor:.3f} ± {spread:.3f}")
    lines, fig = summarize(outcomes)
    print("\n".join(lines))
    print(f"scenarios: {len(outcomes)}  wall {time.perf_counter() - t0:.0f} s on "
          f"{args.workers} workers; type accuracy over all sizes {fig['type_accuracy_all']:.3f}")
    print(f"type_accuracy: {fig['type_accuracy']:.3f} location_accuracy: "
          f"{fig['location_accuracy']:.3f} confidently_wrong: {fig['confidently_wrong']:.3f} "
          f"false_alarm: {fig['false_alarm']:.3f} ece: {fig['ece']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
