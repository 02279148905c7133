"""Archive analysis for the trend store: bags per minute on 1 and 2 local Dask workers.

``rotorcm trend add DIR/`` analyses one bag per task on the study engine
(:func:`rotorcm.apps.study.engine.run_groups`, the code path of the CLI). This bench writes
``--bags`` short simulated bags (JIS 6306 at 2400 rpm, velocity sensor, ``--duration`` s at
4 kHz, waviness ramped), then in interleaved rounds analyses them

- serially in this process (the per-bag cost without Dask, the baseline), and
- on an embedded ``LocalCluster`` of 1 worker process and of 2 worker processes,

each worker warmed up on one bag first (numba kernels loaded), cluster start-up excluded.
Each configuration's best round counts. Parallel efficiency is
``bags_per_min_2 / (2 · bags_per_min_1)``; the ratio serial / 1 worker is the engine's
overhead. The 1-minute load average is printed, since other processes share the cores.

Last line: ``bags_per_min_serial: S bags_per_min_1: X bags_per_min_2: Y efficiency: Z``.

Usage: ``.venv/bin/python bench/trend_archive.py [--bags N] [--duration S] [--rounds R]``
"""

from __future__ import annotations

import argparse
import functools
import logging
import os
import tempfile
import time
from pathlib import Path


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    """Run the bench and print the figures."""
    from rotor_sim_node.recording import record_simulation
    from rotorcm.apps.study.engine import ExecutorOptions, run_groups
    from rotorcm.apps.trendwork import TrendJob, bag_files, evaluate_job, rows_of_bag
    from rotorcm.signals import Quantity

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bags", type=int, default=16)
    ap.add_argument("--duration", type=float, default=2.0, help="seconds per bag")
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args()
    logging.getLogger("distributed").setLevel(logging.ERROR)
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.bags):
            record_simulation(Path(tmp) / f"bag{k:03d}", overrides={
                "inner_waviness_pmax_m": 4e-6 * k / max(1, a.bags - 1), "shaft_speed_hz": 40.0,
                "eccentricity_m": 0.0}, duration_s=a.duration, sample_rate_hz=4000,
                start_ns=10**18 + k * 86_400 * 10**9, sensors=(Quantity.VELOCITY,))
        jobs = [TrendJob(bag=b, machine="bench") for b in bag_files(tmp)]
        warm = functools.partial(rows_of_bag, jobs[0])
        warm()
        best: dict[str, float] = {}
        print(f"{len(jobs)} bags of {a.duration:g} s; load average before: {_load()}")
        for r in range(a.rounds):
            t0 = time.perf_counter()
            for j in jobs:
                rows_of_bag(j)
            runs = {"serial": time.perf_counter() - t0}
            for n in (1, 2):
                stats = run_groups([[j] for j in jobs], evaluate_job, warmup=warm,
                                   options=ExecutorOptions(workers=n), key_prefix="bench-trend")
                runs[f"{n}"] = stats.elapsed_s
                print(f"round {r + 1}, {n} worker(s): {stats.elapsed_s:.2f} s "
                      f"(start-up {stats.startup_s:.1f} s)")
            print(f"round {r + 1}, serial: {runs['serial']:.2f} s")
            for k, v in runs.items():
                best[k] = min(best.get(k, float("inf")), v)
        bpm = {k: 60.0 * len(jobs) / v for k, v in best.items()}
        eff = bpm["2"] / (2 * bpm["1"])
        print(f"load average after: {_load()}; serial / 1 worker throughput "
              f"{bpm['serial'] / bpm['1']:.2f}")
        print(f"bags_per_min_serial: {bpm['serial']:.1f} bags_per_min_1: {bpm['1']:.1f} "
              f"bags_per_min_2: {bpm['2']:.1f} efficiency: {eff:.2f}")


if __name__ == "__main__":
    main()
