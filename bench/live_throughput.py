"""Live throughput of rotor_sim_node + fault_analyzer_node in one process (issue 6).

For increasing sample rates (6 channels each), runs the simulator paced to the wall
clock (real_time_factor 1) with the analyzer (2 s windows every 0.5 s) for ``RUN_S``
seconds and records: the simulator's achieved real-time factor, the analyzer's dropped
samples (sample-index gaps) and the sample-to-report latency (report arrival minus the
stamp of the last sample of its window, wall clock). The highest rate with achieved
RTF >= 0.98 and zero drops is the sustained rate. Baseline for scale: the same pair at
the lowest rate. Last line: ``max_samples_s: X latency_p95_ms: Y``.
"""

from __future__ import annotations

import os
import sys
import threading
import time

import numpy as np

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from rclpy.parameter import Parameter
from rotorcm_msgs.msg import FaultReport

from fault_analyzer_node.node import FaultAnalyzerNode
from rotor_sim_node.node import RotorSimNode
from rotorcm.apps.warmup import warm_up
from rotorcm.messages import time_to_ns
from rotorcm.ros.testing import RosGraph

RATES_HZ = (5000.0, 10000.0, 20000.0, 40000.0, 80000.0)
RUN_S = float(os.environ.get("ROTORCM_BENCH_RUN_S", "8"))
N_CHANNELS = 6


def run_rate(fs: float) -> dict[str, float]:
    """One run at sample rate ``fs``; returns achieved RTF, drops and latencies."""
    latencies: list[float] = []
    lock = threading.Lock()

    def on_report(msg: FaultReport) -> None:
        lat = (time.time_ns() - time_to_ns(msg.header.stamp)) * 1e-6
        with lock:
            latencies.append(lat)

    with RosGraph() as g:
        sim = g.add(RotorSimNode(context=g.context, parameter_overrides=[
            Parameter("sample_rate_hz", value=fs), Parameter("chunk_samples", value=int(fs / 20)),
            Parameter("real_time_factor", value=1.0)]))
        ana = g.add(FaultAnalyzerNode(context=g.context, parameter_overrides=[
            Parameter("window_s", value=2.0), Parameter("hop_s", value=0.5),
            Parameter("spectrum_segment_s", value=2.0)]))
        g.node("bench_watch").create_subscription(FaultReport, "analysis/fault_report",
                                                  on_report, 50)
        time.sleep(1.0)  # first chunk + compile-cache load
        t0, s0 = time.monotonic(), sim._stream.time_s
        time.sleep(RUN_S)
        rtf = (sim._stream.time_s - s0) / (time.monotonic() - t0)
        drops = ana._live.event_counts.get("GAP", 0)
        received = ana._live.blocks_received
    lat = np.array(latencies[1:]) if len(latencies) > 1 else np.array([np.nan])
    return {"rtf": rtf, "drops": drops, "received": received, "reports": len(latencies),
            "lat_med_ms": float(np.median(lat)), "lat_p95_ms": float(np.percentile(lat, 95))}


def main() -> int:
    """Sweep the rates and print the table and the summary line."""
    warm_up(verbose=False)
    print(f"{'rate (Hz)':>10s} {'samples/s':>10s} {'RTF':>6s} {'drops':>6s} {'reports':>8s} "
          f"{'lat med (ms)':>13s} {'lat p95 (ms)':>13s}")
    best, best_p95, base = 0.0, float("nan"), None
    for fs in RATES_HZ:
        r = run_rate(fs)
        base = base or r
        ok = r["rtf"] >= 0.98 and r["drops"] == 0
        print(f"{fs:10.0f} {fs * N_CHANNELS:10.0f} {r['rtf']:6.2f} {r['drops']:6d} "
              f"{r['reports']:8d} {r['lat_med_ms']:13.1f} {r['lat_p95_ms']:13.1f}"
              f"{'' if ok else '  (not sustained)'}", flush=True)
        if not ok:
            break
        best, best_p95 = fs * N_CHANNELS, r["lat_p95_ms"]
    if base is not None:
        print(f"latency p95 at the highest sustained rate vs the lowest rate: "
              f"{best_p95 / base['lat_p95_ms']:.2f}x")
    print(f"max_samples_s: {best:.0f} latency_p95_ms: {best_p95:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
