"""Does a live fault-size fit starve the analyzer's receive and analysis paths? (issue 16)

One simulated inner-race waviness window (JIS 6306, 1500 rpm, 5 kHz, 6 s) is diagnosed; then,
in this process, a *receive loop* (a thread that wakes every 10 ms, as the executor thread
taking a chunk) and an *analysis loop* (a thread analysing that window again and again, as
the analysis worker) run for the time of one fit of the window by
:func:`rotorcm.apps.analyzer_main.fit_job` (the simulator as the forward model), three ways:

- ``idle``: no fit (the baseline, same process);
- ``thread``: the fit in a thread of this process (numba kernels holding the GIL);
- ``process``: the fit in the analyzer's :class:`~fault_analyzer_node.fit_worker.FitWorker`
  (one spawned worker process, as the node runs it; started and warmed before).

Printed per mode: the receive loop's lateness (median, p99, max; ms) and the mean analysis
time of a window (s), each as a ratio to ``idle``. Numbers depend on the load of the machine
(the other cores' users); the ratios between modes of one run are the result.
Last line: ``thread_lateness_p99_ratio: X process_lateness_p99_ratio: Y
thread_analysis_ratio: Z process_analysis_ratio: W``.
"""

from __future__ import annotations

import argparse
import threading
import time

import numpy as np

from fault_analyzer_node.analysis import AnalyzerConfig, analyze
from fault_analyzer_node.fit_worker import FitJob, FitWorker, WorkerMode
from rotor_sim_node.ball_rotor import simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.analyzer_main import MachineModel, fit_job
from rotorcm.apps.calibrate import healthy_start
from rotorcm.bearings import load_preset

FS_HZ = 5000.0
PERIOD_S = 0.01


def _window(window_s: float):
    p = SimParams.from_preset("jis6306", shaft_speed_hz=25.0, inner_waviness_pmax_m=1e-6,
                              inner_waviness_order=9, eccentricity_m=0.0)
    disp, _, shaft = chunk_to_records(simulate(p, window_s, FS_HZ, 2.0))
    cfg = AnalyzerConfig(window_s=window_s)
    d = analyze(disp, bearing=load_preset("jis6306"), shaft=shaft, config=cfg)
    job = FitJob(diagnosis=d, blocks=(disp,), machine=MachineModel(healthy_start(
        SimParams.from_preset("jis6306"))), window_end_ns=1)
    return disp, shaft, cfg, job


def _measure(run_fit, disp, shaft, cfg) -> tuple[np.ndarray, float, float]:
    stop = threading.Event()
    late: list[float] = []
    analyses: list[float] = []

    def receive() -> None:
        last = time.perf_counter()
        while not stop.is_set():
            time.sleep(PERIOD_S)
            now = time.perf_counter()
            late.append(now - last - PERIOD_S)
            last = now

    def analysis() -> None:
        while not stop.is_set():
            t0 = time.perf_counter()
            analyze(disp, bearing=load_preset("jis6306"), shaft=shaft, config=cfg)
            analyses.append(time.perf_counter() - t0)

    threads = [threading.Thread(target=receive), threading.Thread(target=analysis)]
    for t in threads:
        t.start()
    t0 = time.perf_counter()
    run_fit()
    wall = time.perf_counter() - t0
    stop.set()
    for t in threads:
        t.join()
    return np.array(late) * 1e3, float(np.mean(analyses)) if analyses else float("nan"), wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window-s", type=float, default=6.0, help="analysed window (s)")
    args = ap.parse_args()
    disp, shaft, cfg, job = _window(args.window_s)
    print("top hypotheses:", [(h.type.value, round(h.confidence, 2)) for h in
                              job.diagnosis.faults[:2]])
    fit_job(job)  # numba compiled / cache loaded in this process
    worker = FitWorker(fit_job, mode=WorkerMode.PROCESS, timeout_s=600.0)
    first = worker.submit(job).result()  # worker process started and warm
    print(f"fit in the worker process: {first.fit_s:.2f} s; "
          f"{[(f.type, f.size and round(f.size['value'] * 1e6, 3)) for f in first.faults]} µm")
    fit_s = first.fit_s
    modes = {
        "idle": lambda: time.sleep(fit_s),
        "thread": lambda: (lambda t: (t.start(), t.join()))(
            threading.Thread(target=fit_job, args=(job,))),
        "process": lambda: worker.submit(job).result(),
    }
    out = {}
    for name, run in modes.items():
        late, analysis_s, wall = _measure(run, disp, shaft, cfg)
        out[name] = (np.percentile(late, 99), analysis_s)
        print(f"{name:8s} {wall:5.1f} s: receive lateness ms median {np.median(late):6.2f} "
              f"p99 {np.percentile(late, 99):6.1f} max {late.max():6.1f}; analysis of a "
              f"window {analysis_s:.3f} s")
    worker.close()
    base_late, base_an = out["idle"]
    r = {k: (v[0] / base_late, v[1] / base_an) for k, v in out.items()}
    print(f"thread_lateness_p99_ratio: {r['thread'][0]:.1f} "
          f"process_lateness_p99_ratio: {r['process'][0]:.1f} "
          f"thread_analysis_ratio: {r['thread'][1]:.2f} "
          f"process_analysis_ratio: {r['process'][1]:.2f}")


if __name__ == "__main__":
    main()
