"""Motion-type benchmark: the analyzer's call on its default window against a long run's truth.

Draws ``--n`` scenarios (default 100) of the diagnosis benchmark's envelope, 30 % of the
machines balanced, with a fresh seed, printed first (``--seed`` repeats a run). Each is
simulated from rest; after the transient a reference run of ≥ 400 turns gives the truth
from first principles (exact return of the simulator's section states, the largest
Lyapunov exponent of perturbed twins, the two-frequency line set:
:mod:`rotorcm.apps.study.motion_truth`), and the analyzer classifies four consecutive
disjoint windows of its default length (``--window-s`` overrides it) with the drawn sensor
noise (:mod:`rotorcm.apps.study.motion_accuracy`). Prints the confusion matrix truth × call, the
disagreements and the flips between consecutive windows; the last line is

    motion_agreement: X consecutive_agreement: Y n: N

(targets of issue 15: X ≥ 0.90, Y ≥ 0.95).

    .venv/bin/python bench/motion_accuracy.py [--n 100] [--gas 0] [--seed S] [--workers 1]

``--gas N`` adds N gas journal rotors (:mod:`rotorcm.apps.study.motion_gas`: half rotor
mass, speed, unbalance, bore waviness; truth by exact return and the f_s/whirl line set).
"""

from __future__ import annotations

import argparse
import functools
import os
import secrets
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from rotorcm.apps.study.motion_accuracy import (
    MotionOutcome,
    draw_motion_scenarios,
    run_motion_scenario,
    summarize_motion,
)
from rotorcm.apps.study.motion_gas import draw_gas_scenarios, run_gas_scenario


def _call(job: functools.partial) -> MotionOutcome:
    return job()


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100, help="scenarios to draw (default 100)")
    ap.add_argument("--seed", type=int, default=None, help="seed of the draw (default: new)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="processes (default: all cores)")
    ap.add_argument("--sample-rate", type=float, default=20000.0, help="sensor rate (Hz)")
    ap.add_argument("--window-s", type=float, default=None,
                    help="analyzer window (s; default: the node's window_s)")
    ap.add_argument("--gas", type=int, default=0,
                    help="gas journal rotors drawn besides the --n ball-bearing scenarios "
                         "(default 0; 10–25 s each)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else secrets.randbelow(2**31)
    print(f"seed: {seed}  (repeat with --seed {seed})", flush=True)
    if args.window_s is not None and not args.window_s > 0:
        ap.error(f"--window-s must be > 0, got {args.window_s}")
    if args.n < 0 or args.gas < 0:
        ap.error("--n and --gas must be >= 0")
    jobs = [functools.partial(run_motion_scenario, sc, sample_rate_hz=args.sample_rate,
                              window_s=args.window_s)
            for sc in draw_motion_scenarios(seed, args.n)]
    jobs += [functools.partial(run_gas_scenario, sc, window_s=args.window_s)
             for sc in draw_gas_scenarios(seed, args.gas)]
    t0 = time.perf_counter()
    outcomes = []
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        for i, o in enumerate(pool.map(_call, jobs, chunksize=1), 1):
            outcomes.append(o)
            if i % 10 == 0:
                print(f"  {i}/{len(jobs)} scenarios, {time.perf_counter() - t0:.0f} s",
                      file=sys.stderr, flush=True)
    lines, fig = summarize_motion(outcomes)
    print("\n".join(lines))
    print(f"scenarios: {len(outcomes)}  wall {time.perf_counter() - t0:.0f} s on "
          f"{args.workers} workers; kind agreement (periodic / quasi-periodic / chaotic) "
          f"{fig['kind_agreement']:.3f}")
    print(f"motion_agreement: {fig['motion_agreement']:.3f} consecutive_agreement: "
          f"{fig['consecutive_agreement']:.3f} n: {int(fig['n'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
