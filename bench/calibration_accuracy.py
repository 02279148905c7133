"""Calibration accuracy on randomized machines (issue 16 item 2).

Each scenario draws a machine from the jis6306 preset with the radial gap 0.6-2x, the
journal damping 0.3-3x, the shaft stiffness 0.5-2x and the eccentricity 0.5-2x of the
preset's (log-uniform) at a random speed (1200-3600 rpm), simulates a healthy displacement
record (DC-coupled, no sensor noise) and calibrates it from the preset
(:func:`rotorcm.apps.calibrate.calibrate_machine`). A parameter is *recovered* within 20 %
of the truth; the calibration *converged* when its misfit is at most MISFIT_OK.

    PYTHONPATH=. python bench/calibration_accuracy.py --n 10 [--seed S]

A fresh seed is drawn and printed unless --seed repeats one. The last line is
``recovered_all_20pct: X converged: Y honest: Z wall_s_median: W`` (honest: the fraction of
calibrations whose verdict is right, converged and recovered or not converged and not).
Each line gives the errors, the width of each 68 % interval (high / low) and the misfit.
"""

from __future__ import annotations

import argparse
import secrets
import time

import numpy as np

from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.calibrate import CALIBRATED, calibrate_machine

FACTORS = {"radial_gap_m": (0.6, 2.0), "journal_damping_n_s_per_m": (0.3, 3.0),
           "shaft_stiffness_n_per_m": (0.5, 2.0), "eccentricity_m": (0.5, 2.0)}
RPM = (1200.0, 3600.0)
TOLERANCE = 0.2


def _get(params: SimParams, key: str) -> float:
    return float(params.get_param(key))  # type: ignore[arg-type]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10, help="machines")
    ap.add_argument("--seed", type=int, default=None, help="repeat a seed")
    ap.add_argument("--duration", type=float, default=4.0, help="record length (s)")
    ap.add_argument("--sample-rate", type=float, default=5000.0, help="Hz")
    args = ap.parse_args()
    seed = args.seed if args.seed is not None else secrets.randbits(31)
    print(f"seed {seed}")
    rng = np.random.default_rng(seed)
    preset = SimParams.from_preset("jis6306")
    keys = [k for k, _ in CALIBRATED]
    rec_all, conv, honest, walls = [], [], [], []
    per: dict[str, list[bool]] = {k: [] for k in keys}
    cover: dict[str, list[bool]] = {k: [] for k in keys}
    for i in range(args.n):
        f = {k: float(np.exp(rng.uniform(*np.log(FACTORS[k])))) for k in keys}
        rpm = float(rng.uniform(*RPM))
        truth = preset.with_updates(shaft_speed_hz=rpm / 60.0, **{
            k: f[k] * _get(preset, k) for k in keys})
        rec = chunk_to_records(simulate(truth, args.duration, args.sample_rate, 1.0))[0]
        t0 = time.perf_counter()
        cal = calibrate_machine(rec, rpm / 60.0, preset)
        wall = time.perf_counter() - t0
        err = {e.parameter: e.value / _get(truth, e.parameter) - 1.0
               for e in cal.estimates}
        ok = all(abs(v) <= TOLERANCE for v in err.values())
        inside = {e.parameter: e.low <= _get(truth, e.parameter) <= e.high
                  for e in cal.estimates}
        width = {e.parameter: e.high / e.low for e in cal.estimates}
        for k in keys:
            per[k].append(abs(err[k]) <= TOLERANCE)
            cover[k].append(inside[k] or abs(err[k]) <= TOLERANCE)
        rec_all.append(ok)
        conv.append(cal.converged)
        honest.append(ok == cal.converged)
        walls.append(wall)
        print(f"{i:2d} {rpm:5.0f} rpm  factors " + " ".join(f"{f[k]:.2f}" for k in keys)
              + "  errors " + " ".join(f"{100 * err[k]:+5.1f}%" for k in keys)
              + "  interval x" + " ".join(f"{width[k]:.2f}" for k in keys)
              + f"  misfit {cal.misfit:5.2f} {'ok ' if cal.converged else 'NOT'}"
              f"  {cal.evaluations} runs {wall:5.1f} s", flush=True)
    print("per parameter within 20 %: " + ", ".join(
        f"{k} {np.mean(v):.2f}" for k, v in per.items()))
    print("per parameter within 20 % or the truth inside the 68 % interval: " + ", ".join(
        f"{k} {np.mean(v):.2f}" for k, v in cover.items()))
    print(f"recovered_all_20pct: {np.mean(rec_all):.2f} converged: {np.mean(conv):.2f} "
          f"honest: {np.mean(honest):.2f} wall_s_median: {np.median(walls):.1f}")


if __name__ == "__main__":
    main()
