"""Speed of the ball-bearing rotor simulator vs SciPy ``solve_ivp(RK45)`` (issue 3).

Case: JIS 6306 preset with unbalance (e = 50 μm) and outer-race waviness (Pmax = 1 μm, N = 7)
at 1000 rpm, 2 s simulated with 20 kHz output, both started from the same static equilibrium
with the same tolerances (docs/model.md §5: rtol 1e-8, atol 1e-12 m / 1e-9 m/s, max_step
min(T_s/128, T_vc/40)):

(a) ``BallBearingRotor.advance`` — numba Dormand–Prince 5(4) with dense output;
(b) ``scipy.integrate.solve_ivp(method="RK45", t_eval=grid)`` on the NumPy-vectorised RHS of
    ``tests/rotor_sim_node/naive.py`` (the way a user would otherwise write it).

Prints wall and CPU times, the real-time factor, the max trajectory difference and the sweep
throughput on all cores; the last line is ``speedup_vs_scipy: X realtime_factor: Y``.
Compilation is excluded (a warm-up run first); times are the best of ``--repeat`` runs for (a).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "rotor_sim_node"))

import naive  # noqa: E402  (the NumPy twin, shared with the tests)

from rotor_sim_node.ball_rotor import BallBearingRotor, max_step_s  # noqa: E402
from rotor_sim_node.params import SimParams  # noqa: E402
from rotorcm.apps.sweep import run_sweep  # noqa: E402

DURATION_S = 2.0
FS_HZ = 20_000.0


def main() -> int:
    """Run the benchmark and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of (a); best is reported")
    ap.add_argument("--sweep-values", type=int, default=8, help="values in the sweep check")
    args = ap.parse_args()

    prm = SimParams.from_preset("jis6306", eccentricity_m=5e-5, outer_waviness_pmax_m=1e-6,
                                outer_waviness_order=7)
    n = round(DURATION_S * FS_HZ)
    print(f"case: jis6306, 1000 rpm, e = 50 um, outer waviness N = 7, Pmax = 1 um; "
          f"{DURATION_S:g} s at {FS_HZ:g} Hz; rtol {prm.integrator.rtol:g}, atol "
          f"{prm.integrator.atol_m:g} m / {prm.integrator.atol_m_per_s:g} m/s, max_step "
          f"{max_step_s(prm) * 1e3:.3f} ms")

    t = time.perf_counter()
    BallBearingRotor(prm, sample_rate_hz=FS_HZ).advance(200)
    print(f"(a) numba compile/cache load: {time.perf_counter() - t:.2f} s (excluded)")
    walls, cpus = [], []
    for _ in range(args.repeat):
        rotor = BallBearingRotor(prm, sample_rate_hz=FS_HZ)
        z0 = rotor.state
        t, c = time.perf_counter(), time.process_time()
        chunk = rotor.advance(n)
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    wall_a, cpu_a = min(walls), min(cpus)
    print(f"(a) numba DP5: wall {wall_a * 1e3:.1f} ms (runs: "
          f"{', '.join(f'{w * 1e3:.1f}' for w in walls)}), cpu {cpu_a * 1e3:.1f} ms, "
          f"{chunk.stats['steps']} steps, {chunk.stats['rejected']} rejected, "
          f"{chunk.stats['rhs_evaluations']} RHS")

    times = np.arange(n) / FS_HZ
    atol = np.r_[np.full(6, prm.integrator.atol_m), np.full(6, prm.integrator.atol_m_per_s)]
    t, c = time.perf_counter(), time.process_time()
    sol = solve_ivp(naive.make_rhs(prm), (0.0, DURATION_S), z0, method="RK45", t_eval=times,
                    rtol=prm.integrator.rtol, atol=atol, max_step=max_step_s(prm))
    wall_b, cpu_b = time.perf_counter() - t, time.process_time() - c
    print(f"(b) SciPy RK45 + NumPy RHS: wall {wall_b:.2f} s, cpu {cpu_b:.2f} s, "
          f"{sol.nfev} RHS, status {sol.status}")

    diff = np.max(np.abs(sol.y[:6] - chunk.displacement))
    span = np.max(np.ptp(chunk.displacement, axis=1))
    print(f"max trajectory difference (6 displacements): {diff:.3e} m "
          f"({diff / span:.2e} of the largest peak-to-peak {span:.3e} m)")

    workers = os.cpu_count() or 1
    values = np.linspace(1200.0, 2400.0, args.sweep_values) / 60.0
    base = prm.with_updates(eccentricity_m=0.0)
    res = run_sweep(base, "shaft_speed_hz", values, workers=workers)
    rate = len(values) / res.elapsed_s * 60.0
    print(f"sweep throughput: {rate:.1f} parameter values/min on {workers} cores "
          f"({len(values)} speeds 1200-2400 rpm, 200 rev (>= 1 s) discarded + 100 "
          f"{res.section.value}-section points each, {res.elapsed_s:.1f} s)")

    speedup = wall_b / wall_a
    rtf = DURATION_S / wall_a
    print(f"realtime factor on cpu time: {DURATION_S / cpu_a:.1f}; speedup on cpu time: "
          f"{cpu_b / cpu_a:.1f}")
    print(f"speedup_vs_scipy: {speedup:.1f} realtime_factor: {rtf:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
