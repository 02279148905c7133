"""``rotorcm demo``: the main job behind ``make demo``.

Starts, in one process and one ROS graph, the rotor simulator with an injected fault, the
fault analyzer and the recorder; shows the live diagnosis as it converges (one status
line); changes the fault at run time once and shows the diagnosis follow; after about a
minute writes the bag under ``bags/`` and prints the final diagnosis next to the injected
truth and the ``rotorcm info`` summary of the bag.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

HELP = "run the demonstration (simulate a faulty rotor, analyze it live, record a bag)"
DESCRIPTION = __doc__


@dataclass(frozen=True)
class Phase:
    """One stage of the demo: what is injected into the simulator."""

    title: str
    truth: str
    params: dict[str, float]


PHASES = (
    Phase("inner-race waviness N = 9, 1 µm (balanced rotor)", "inner_race_waviness",
          {"eccentricity_m": 0.0, "inner_waviness_pmax_m": 1e-6, "inner_waviness_order": 9}),
    Phase("the waviness is repaired, an unbalance of 50 µm appears", "unbalance",
          {"inner_waviness_pmax_m": 0.0, "eccentricity_m": 5e-5}),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm demo``."""
    parser.add_argument("--duration-s", type=float, default=60.0,
                        help="wall time of the demo (s, default 60); the fault changes halfway")
    parser.add_argument("--speed-rpm", type=float, default=1000.0, help="shaft speed (rpm)")
    parser.add_argument("--out", default="bags/demo", help="bag directory (default bags/demo); "
                        "an existing one is replaced only if it is a demo bag")
    parser.add_argument("--force", action="store_true",
                        help="replace --out even if it is not a bag written by rotorcm demo")


def validate(args: argparse.Namespace) -> str | None:
    """Positive duration (≥ 20 s for two analysis windows per phase) and speed; an existing
    --out only if it is a demo bag (or --force)."""
    if args.duration_s < 20:
        return f"--duration-s must be >= 20 (two phases of >= 10 s), got {args.duration_s}"
    if not args.speed_rpm > 0:
        return f"--speed-rpm must be > 0, got {args.speed_rpm}"
    from rotorcm.apps.cli._output import replaceable_bag

    why = None if args.force else replaceable_bag(args.out, marker="rotorcm.demo")
    if why:
        return (f"refusing to replace --out {args.out}: {why}. Give a new path, or --force "
                "to replace it")
    return None


class _Watcher:
    """Latest /diagnostics status and fault report, kept by a plain node."""

    def __init__(self, node) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rotorcm_msgs.msg import FaultReport

        self.status = None
        self.report = None
        self.lock = threading.Lock()
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        node.create_subscription(FaultReport, "analysis/fault_report", self._on_report, 10)

    def _on_diag(self, msg) -> None:
        with self.lock:
            self.status = msg.status[0] if msg.status else None

    def _on_report(self, msg) -> None:
        with self.lock:
            self.report = msg

    def line(self) -> str:
        from rotorcm.ros.diagnostics import level_of

        with self.lock:
            st = self.status
        if st is None:
            return "waiting for /diagnostics"
        return f"{level_of(st).name:5s} {st.message}"


def _hypotheses(report) -> str:
    if report is None:
        return "no report"
    if not report.hypotheses:
        return "healthy (no hypothesis)"
    return "; ".join(f"{h.fault_type} {h.confidence:.2f}" for h in report.hypotheses[:3])


def run(args: argparse.Namespace) -> int:
    """Run the live demo; see the module docstring."""
    from rclpy.parameter import Parameter

    from fault_analyzer_node.node import FaultAnalyzerNode
    from rotor_sim_node.node import RotorSimNode
    from rotorcm.apps.cli._output import remove_replaced
    from rotorcm.bag import BagReader, describe
    from rotorcm.ros.recorder import Recorder
    from rotorcm.ros.testing import RosGraph

    out = Path(args.out)
    remove_replaced(out)  # a demo bag (checked by validate) or --force
    out.parent.mkdir(parents=True, exist_ok=True)
    shaft_hz = args.speed_rpm / 60.0
    first = PHASES[0]
    print("rotorcm demo: JIS 6306 three-mass rotor, live analysis over ROS 2, recorded to MCAP")
    print(f"  speed {args.speed_rpm:.0f} rpm ({shaft_hz:.2f} Hz), 5 kHz sensors, "
          f"{args.duration_s:.0f} s, analyzer window 10 s every 2 s")
    sim_params = [Parameter("sample_rate_hz", value=5000.0),
                  Parameter("chunk_samples", value=500),
                  Parameter("machine_id", value="demo_rotor"),
                  Parameter("shaft_speed_hz", value=shaft_hz)]
    sim_params += [Parameter(k, value=v) for k, v in first.params.items()]
    ana_params = [Parameter("window_s", value=10.0), Parameter("hop_s", value=2.0),
                  Parameter("spectrum_segment_s", value=10.0),
                  Parameter("machine_id", value="demo_rotor"),
                  Parameter("rotor_model", value="jis6306")]
    finals: list[tuple[Phase, object]] = []
    tty = sys.stdout.isatty()
    with RosGraph() as graph:
        sim = graph.add(RotorSimNode(context=graph.context, parameter_overrides=sim_params))
        graph.add(FaultAnalyzerNode(context=graph.context, parameter_overrides=ana_params))
        recorder = graph.add(Recorder(out, context=graph.context, topics=[
            "vibration/displacement", "vibration/velocity", "shaft/reference",
            "analysis/fault_report", "/diagnostics"],
            custom_data={"rotorcm.demo": "live demo: " + " -> ".join(p.truth for p in PHASES)}))
        watcher = _Watcher(graph.node("demo_watcher"))
        t0 = time.monotonic()
        half = args.duration_s / 2
        for i, phase in enumerate(PHASES):
            if i:
                res = sim.set_parameters([Parameter(k, value=v) for k, v in phase.params.items()])
                bad = [r.reason for r in res if not r.successful]
                if bad:
                    print(f"\nERROR: run-time parameter change rejected: {bad}", file=sys.stderr)
                    return 1
            print(f"\n[{time.monotonic() - t0:5.1f} s] injected: {phase.title}")
            t_end = t0 + half * (i + 1)
            shown = ""
            while time.monotonic() < t_end:
                line = watcher.line()
                stamp = f"  [{time.monotonic() - t0:5.1f} s] "
                if tty:  # one status line, rewritten in place
                    sys.stdout.write(f"\r{stamp}{line:<90.90s}")
                elif line != shown:  # a log or pipe: print changes only
                    sys.stdout.write(f"{stamp}{line}\n")
                shown = line
                sys.stdout.flush()
                time.sleep(0.5)
            with watcher.lock:
                finals.append((phase, watcher.report))
        counts = recorder.stop()
    print("\n\nfinal diagnosis per phase (analyzer) vs injected truth:")
    ok = True
    for phase, report in finals:
        top = report.hypotheses[0].fault_type if report is not None and report.hypotheses \
            else "healthy"
        hit = top == phase.truth
        ok &= hit
        print(f"  truth {phase.truth:22s} diagnosed {top:22s} {'OK' if hit else 'MISMATCH'}  "
              f"[{_hypotheses(report)}]")
    print(f"\nrecorded {sum(counts.values())} messages to {out}\n")
    with BagReader(out) as reader:
        print(describe(reader))
    return 0 if ok else 3
