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

(type and location accuracy over the upper 80 % of each size range, healthy runs included).

    .venv/bin/python bench/diagnosis_accuracy.py [--n 300] [--seed S] [--workers 2]
"""

from __future__ import annotations

import argparse
import functools
import os
import secrets
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from fault_analyzer_node.calibration import default_calibration
from rotorcm.apps.study.accuracy import (
    calibrated_outcome,
    draw_scenarios,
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
    args = ap.parse_args(argv)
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
    maps = default_calibration()
    if maps is not None:  # the opt-in map of AnalyzerConfig(calibration=...), applied after
        _, cal = summarize([calibrated_outcome(o, maps) for o in outcomes])
        print(f"with the opt-in confidence map (fault_analyzer_node/confidence_calibration.json"
              f"): confidently_wrong: {cal['confidently_wrong']:.3f} "
              f"false_alarm: {cal['false_alarm']:.3f} ece: {cal['ece']:.3f}")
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
