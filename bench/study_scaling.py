"""Scaling of parameter studies: points per minute on 1 and 2 local Dask workers.

The same ball-bearing study (JIS 6306, 20 speeds × 2 radial gaps, docs/model.md §5 windows
shortened to 100 + 100 revolutions, 2 points per task) runs

- serially in this process (per-point cost without Dask), and
- on two loopback ``LocalCluster``s started side by side, one with 1 worker process and
  one with 2, through the engine's ``scheduler=`` path (the same code as the embedded
  default cluster),

in interleaved rounds (plain processes, 1 worker, 2 workers, ...), so a change of the
machine load hits every configuration alike; each configuration's best round counts.
Throughput is over the computation only (cluster start-up is reported separately); the
parallel efficiency is ``points_per_min_2 / (2 · points_per_min_1)``. The 1-minute load
average is printed before and after, since other processes may share the cores.

The machine's own ceiling is measured too: the same study run serially in one plain process,
then in two plain processes side by side (no Dask). On a virtual machine the hypervisor may
give two busy vCPUs less than two cores' time (the *steal* column of ``/proc/stat``, printed
per round); the ratio of the two is the best any engine could reach here, and the engine's
efficiency divided by it is the part the engine itself loses.

Last line: ``points_per_min_1: X points_per_min_2: Y efficiency: Z``.

Usage: ``.venv/bin/python bench/study_scaling.py [--speeds N] [--rounds R]``
"""

from __future__ import annotations

import argparse
import logging
import os
import tempfile
import time
from pathlib import Path

import numpy as np

STUDY = """\
name: bench-scaling
model: ball_bearing
preset: jis6306
fixed:
  eccentricity_m: 5.0e-5
sweep:
  - parameter: shaft_speed_hz
    grid: {{from: 20.0, to: 60.0, steps: {n0}}}
  - parameter: radial_gap_m
    values: [0.0, 5.0e-6]
simulation:
  transient_revolutions: 100
  continued_transient_revolutions: 50
  kept_revolutions: 100
  samples_per_revolution: 32
keep:
  poincare: [disc_x, disc_y]
  motion: true
  amplitude: [disc_x]
execution:
  points_per_task: 2
output: results
"""


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def _cpu_times() -> tuple[int, int]:
    """(steal, total) jiffies of all CPUs from ``/proc/stat`` ((0, 0) where unavailable)."""
    try:
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
    except (OSError, ValueError):
        return 0, 0
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


def _steal_since(t0: tuple[int, int]) -> str:
    s1, n1 = _cpu_times()
    return f"{100.0 * (s1 - t0[0]) / (n1 - t0[1]):.0f} %" if n1 > t0[1] else "n/a"


def _plain_serial_run(text: str, out_dir: str) -> float:
    """Run the study serially in this (child) process; return its computation time (s)."""
    from rotorcm.apps.study import ExecutorOptions, parse_study, run_study, warm_up

    logging.getLogger("distributed").setLevel(logging.ERROR)
    warm_up("ball_bearing")
    spec = parse_study(text, base_dir=Path(out_dir))
    return run_study(spec, options=ExecutorOptions(serial=True), progress=False).stats.elapsed_s


class _PlainPair:
    """Two spawned plain processes (no Dask) running the study serially: the ceiling."""

    def __init__(self, text: str, tmp: str) -> None:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.text, self.tmp = text, tmp
        self.pool = ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn"))
        list(self.pool.map(_plain_serial_run, [text] * 2, [f"{tmp}/warm_{i}" for i in range(2)]))

    def round(self, k: int) -> tuple[float, float]:
        """(solo, side-by-side) computation times (s) of round ``k``; prints the steal."""
        t0 = _cpu_times()
        solo = self.pool.submit(_plain_serial_run, self.text, f"{self.tmp}/solo_{k}").result()
        steal_solo = _steal_since(t0)
        t0 = _cpu_times()
        both = max(self.pool.map(_plain_serial_run, [self.text] * 2,
                                 [f"{self.tmp}/pair_{k}_{i}" for i in range(2)]))
        print(f"round {k + 1}, plain processes: solo {solo:.2f} s (steal {steal_solo}), two "
              f"side by side {both:.2f} s each (steal {_steal_since(t0)}): ceiling "
              f"{solo / both:.2f}")
        return solo, both

    def close(self) -> None:
        self.pool.shutdown()


def main() -> None:
    from distributed import LocalCluster

    from rotorcm.apps.study import (
        ExecutorOptions,
        parse_study,
        read_results,
        run_study,
        same_numbers,
        warm_up,
    )

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=20, help="speeds (points = 2 × this)")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds")
    args = ap.parse_args()
    logging.getLogger("distributed").setLevel(logging.ERROR)
    text = STUDY.format(n0=args.speeds)
    print(f"cores: {os.cpu_count()}  load average (1/5/15 min) before: {_load()}")
    warm_up("ball_bearing")
    with tempfile.TemporaryDirectory() as tmp:
        def run(label: str, opts: ExecutorOptions, k: int):
            spec = parse_study(text, base_dir=Path(tmp) / f"{label}_{k}")
            s = run_study(spec, options=opts, progress=False)
            return s, read_results(spec.output, complete=True)

        serial, ref = run("serial", ExecutorOptions(serial=True), 0)
        cost = ref.column("cost_s").to_numpy()
        scpu = ref.column("cpu_s").to_numpy()
        print(f"   serial: {serial.computed} points in {serial.stats.elapsed_s:6.2f} s = "
              f"{serial.stats.points_per_min:7.1f} points/min; per-point cost "
              f"{cost.mean():.3f} s wall mean ({cost.min():.3f}–{cost.max():.3f} s), "
              f"{scpu.mean():.3f} s CPU")
        t0 = time.perf_counter()
        plain = _PlainPair(text, tmp)
        clusters = {n: LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                    silence_logs=logging.ERROR)
                    for n in (1, 2)}
        print(f"two plain processes and two local clusters (1 and 2 workers) up in "
              f"{time.perf_counter() - t0:.1f} s")
        best = {1: 0.0, 2: 0.0}
        cpu = {1: [], 2: []}
        ceilings, relative = [], []
        same = True
        try:
            for k in range(args.rounds):
                solo, both = plain.round(k)
                ceilings.append(solo / both)
                ppm = {}
                for n, lc in clusters.items():
                    t_cpu = _cpu_times()
                    s, table = run(f"w{n}", ExecutorOptions(scheduler=lc.scheduler_address), k)
                    same &= same_numbers(table, ref)
                    wcost = table.column("cost_s").to_numpy().mean()
                    ccost = table.column("cpu_s").to_numpy().mean()
                    cpu[n].append(ccost)
                    ppm[n] = s.stats.points_per_min
                    print(f"round {k + 1}, {n} worker(s): {s.stats.elapsed_s:6.2f} s = "
                          f"{ppm[n]:7.1f} points/min (per point {wcost:.3f} s wall, "
                          f"{ccost:.3f} s CPU; steal {_steal_since(t_cpu)}; load {_load()})")
                    best[n] = max(best[n], ppm[n])
                eff_k = ppm[2] / (2.0 * ppm[1])
                relative.append(eff_k / ceilings[-1])
                print(f"round {k + 1}: efficiency {eff_k:.2f}, of the ceiling {relative[-1]:.2f}")
        finally:
            for lc in clusters.values():
                lc.close()
            plain.close()
    p1, p2 = best[1], best[2]
    eff = p2 / (2.0 * p1)
    print(f"identical numbers serial / 1 worker / 2 workers: {same}")
    print(f"best rounds: 1 worker {p1:.1f}, 2 workers {p2:.1f} points/min; serial "
          f"{serial.stats.points_per_min:.1f}; speed-up 2 vs 1 worker {p2 / p1:.2f}×")
    c1, c2 = min(cpu[1]), min(cpu[2])
    print(f"CPU per point (best round): 1 worker {c1:.3f} s, 2 workers {c2:.3f} s; "
          f"CPU-bound efficiency {c1 / c2:.2f} (what idle cores would give, minus idle time)")
    print(f"load average after: {_load()}")
    print(f"machine ceiling (two plain processes vs one, per round): "
          f"{', '.join(f'{c:.2f}' for c in ceilings)}; engine efficiency as a fraction of the "
          f"same round's ceiling: {', '.join(f'{r:.2f}' for r in relative)} (median "
          f"{float(np.median(relative)):.2f})")
    print(f"points_per_min_1: {p1:.1f} points_per_min_2: {p2:.1f} efficiency: {eff:.2f}")


if __name__ == "__main__":
    main()
