"""Soak: resident memory of ``fault_analyzer_node`` at 20 kHz × 6 channels (issue 17).

The analyzer node runs in this process (its own ROS graph, domain and namespace, default
parameters: 4 s windows every 1 s). A feeder node publishes, paced to the wall clock, the synthetic
two-tone stream of :func:`rotorcm.bag.synthetic.vibration_stream` (6 channels, 20 kHz,
1000-sample chunks = 20 VibrationChunk messages/s, one ShaftReference per chunk) for
``--minutes`` (default 5). The process RSS (``VmRSS`` of ``/proc/self/status``) is sampled
every ``--sample-s`` seconds. After the warm-up (the first ``--warmup-min`` minutes, default
1: numba caches, FFT plans, the first full window), the growth is the least-squares slope
of RSS against time. The baseline for scale is the RSS at the end of the warm-up.

Last line: ``rss_growth_mb_per_min: X`` (target ≤ 0.5).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from rclpy.qos import qos_profile_sensor_data
from rotorcm_msgs.msg import FaultReport, ShaftReference, VibrationChunk

from fault_analyzer_node.node import FaultAnalyzerNode
from rotorcm.apps.warmup import warm_up
from rotorcm.bag.synthetic import vibration_stream
from rotorcm.ros.testing import RosGraph, wait_for

SAMPLE_RATE_HZ = 20_000.0
N_CHANNELS = 6
CHUNK = 1000


def rss_mb() -> float:
    """Resident set size of this process (MB, from /proc/self/status VmRSS)."""
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    msg = "VmRSS not in /proc/self/status"
    raise RuntimeError(msg)


def growth_mb_per_min(t_s: np.ndarray, rss: np.ndarray) -> float:
    """Least-squares slope of RSS (MB) against time (s), in MB/min."""
    if t_s.size < 2:
        return float("nan")
    return float(np.polyfit(t_s, rss, 1)[0] * 60.0)


def soak(minutes: float, sample_s: float, warmup_min: float) -> dict[str, object]:
    """Run the node for ``minutes`` of wall time; returns the RSS samples and counts."""
    reports = [0]
    samples: list[tuple[float, float]] = []
    ns = f"/soak{os.getpid()}"  # a namespace of its own: no cross-talk on a shared domain
    with RosGraph() as g:
        ana = g.add(FaultAnalyzerNode(context=g.context, namespace=ns))
        feeder = g.node("soak_feeder", namespace=ns)
        vib = feeder.create_publisher(VibrationChunk, "vibration/displacement",
                                      qos_profile_sensor_data)
        shaft = feeder.create_publisher(ShaftReference, "shaft/reference",
                                        qos_profile_sensor_data)

        def on_report(_msg: FaultReport) -> None:
            reports[0] += 1

        g.node("soak_watch", namespace=ns).create_subscription(FaultReport, "analysis/fault_report",
                                                 on_report, 10)
        if not wait_for(lambda: vib.get_subscription_count() > 0, 20.0):
            raise RuntimeError("analyzer did not subscribe")
        n_blocks = int(minutes * 60 * SAMPLE_RATE_HZ / CHUNK) + 1
        stream = vibration_stream(n_blocks, n_channels=N_CHANNELS, samples_per_block=CHUNK,
                                  sample_rate_hz=SAMPLE_RATE_HZ, start_ns=time.time_ns())
        t0 = time.monotonic()
        t_next_sample = t0
        behind = 0
        for i, (_stamp, vraw, sraw) in enumerate(stream):
            t_due = t0 + i * CHUNK / SAMPLE_RATE_HZ
            delay = t_due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -1.0:
                behind += 1
            vib.publish(vraw)
            shaft.publish(sraw)
            now = time.monotonic()
            if now >= t_next_sample:
                samples.append((now - t0, rss_mb()))
                t_next_sample += sample_s
                el = now - t0
                if len(samples) % max(1, round(60 / sample_s)) == 1:
                    print(f"  t {el / 60:5.2f} min  RSS {samples[-1][1]:7.1f} MB  "
                          f"reports {reports[0]}", flush=True)
        received = ana._live.blocks_received
        gaps = ana._live.event_counts.get("GAP", 0)
    t = np.array([s[0] for s in samples])
    rss = np.array([s[1] for s in samples])
    keep = t >= warmup_min * 60.0
    return {"t": t, "rss": rss, "keep": keep, "reports": reports[0], "received": received,
            "sent": n_blocks, "gaps": gaps, "behind": behind}


def main(argv: list[str] | None = None) -> int:
    """Parse the options, soak, print the per-minute table and the summary line."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=5.0, help="wall time of the soak (min)")
    ap.add_argument("--warmup-min", type=float, default=1.0,
                    help="minutes excluded from the growth fit (default 1)")
    ap.add_argument("--sample-s", type=float, default=5.0, help="RSS sampling period (s)")
    args = ap.parse_args(argv)
    if not args.minutes > args.warmup_min:
        ap.error("--minutes must exceed --warmup-min")
    warm_up(verbose=False)
    rss0 = rss_mb()
    print(f"analyzer soak: {SAMPLE_RATE_HZ:g} Hz x {N_CHANNELS} channels, {CHUNK}-sample "
          f"chunks, default node parameters, {args.minutes:g} min (warm-up "
          f"{args.warmup_min:g} min); RSS before the graph {rss0:.1f} MB", flush=True)
    r = soak(args.minutes, args.sample_s, args.warmup_min)
    t, rss, keep = r["t"], r["rss"], r["keep"]
    base = float(rss[keep][0]) if keep.any() else float("nan")
    print(f"chunks sent {r['sent']}, received by the analyzer {r['received']} "
          f"({r['gaps']} gaps), fault reports {r['reports']}, publisher > 1 s behind "
          f"{r['behind']} times")
    print(f"RSS after warm-up {base:.1f} MB, peak {rss.max():.1f} MB, end {rss[-1]:.1f} MB")
    for m in range(int(np.ceil(t[-1] / 60.0))):
        sel = (t >= 60 * m) & (t < 60 * (m + 1))
        if sel.any():
            print(f"  minute {m + 1}: RSS {rss[sel].min():7.1f} .. {rss[sel].max():7.1f} MB")
    g = growth_mb_per_min(t[keep], rss[keep])
    print(f"growth after warm-up: {g:+.3f} MB/min ({100 * g / base:+.3f} % of the post-warm-up "
          "RSS per minute)")
    print(f"rss_growth_mb_per_min: {g:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
