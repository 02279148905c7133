"""``rotorcm demo``: the main job behind ``make demo``.

Starts, in one process and one ROS graph, the rotor simulator with an injected fault, the
fault analyzer and the recorder; shows the live diagnosis as it converges (one status
line); changes the fault at run time once and shows the diagnosis follow; after about a
minute writes the bag under ``bags/`` and prints the final diagnosis next to the injected
truth and the ``rotorcm info`` summary of the bag.

The analyzer has the simulator as the forward model of its fault-size fits
(:data:`rotorcm.apps.analyzer_main.SIMULATOR`, as the ``fault_analyzer_node`` executable)
and, as its machine model, the demo's own simulator parameters (healthy). Once a phase's
diagnosis is confirmed (``/diagnostics`` says the injected fault is confirmed, the report's
top hypothesis is that fault, and a whole window of the phase has been analysed), the demo
asks ``~/fit`` for the size and prints it, e.g. ``estimated
inner_waviness_pmax 1.02 [0.95, 1.1] µm, misfit 0.8 (injected 1 µm)``, and for unbalance
the ISO 21940-11 balance grade at the shaft speed. A fit that fails or does not finish is
a note; the demo goes on.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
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


#: a phase's first window of its own fault only: analyzer window + one hop + margin (s)
SETTLE_S = 13.0
#: longest wait for a phase's fit once the phase is over (s)
FIT_WAIT_S = 20.0


def machine_params(shaft_hz: float):
    """The demo's simulator as it starts (JIS 6306 at ``shaft_hz``, the first phase's
    parameters: a balanced rotor) without fault sizes or noise: the machine model of its
    fits (:func:`rotorcm.apps.calibrate.healthy_start`)."""
    from rotor_sim_node.params import SimParams
    from rotorcm.apps.calibrate import healthy_start

    return healthy_start(SimParams.from_preset("jis6306", shaft_speed_hz=shaft_hz,
                                               **PHASES[0].params))


def write_demo_machine(path: Path, shaft_hz: float) -> Path:
    """:func:`machine_params` as a ``rotorcm calibrate`` machine file at ``path``."""
    from rotorcm.apps.calibrate import Calibration, write_machine_file

    write_machine_file(path, Calibration(params=machine_params(shaft_hz), estimates=[],
                                         misfit=0.0), source="rotorcm demo (simulator)")
    return path


def fit_lines(response, phase: Phase, shaft_hz: float) -> list[str]:
    """What the demo prints of a ``~/fit`` answer: per fitted hypothesis ``estimated <name>
    <value> [<low>, <high>] <unit>, misfit m`` with the injected value beside it, and for
    unbalance the ISO 21940-11 grade; a note when nothing was fitted."""
    import math

    from fault_analyzer_node.fit_worker import size_text
    from fault_analyzer_node.model_fit import balance_grade

    if not response.success:
        return [f"note: fault size not estimated ({response.message})"]
    out = []
    for h in response.hypotheses:
        if not h.size_parameter or not math.isfinite(h.size_value):
            out.append(f"note: {h.fault_type} not sized ({h.size_note or 'no size'})")
            continue
        key, text = size_text({"parameter": h.size_parameter, "unit": h.size_unit,
                               "value": h.size_value, "low": h.size_low,
                               "high": h.size_high})
        name, _, unit = key.removeprefix("estimated ").rpartition(" (")
        unit = unit.rstrip(")")
        scale = 1e6 if unit == "µm" else 1.0
        truth = phase.params.get(h.size_parameter)
        injected = f" (injected {truth * scale:.3g} {unit})" if truth is not None else ""
        out.append(f"estimated {name} {text} {unit}, misfit {h.misfit:.2f}{injected}")
        if h.size_parameter == "eccentricity_m" and h.size_value >= 0:
            g, grade = balance_grade(min(h.size_value, 1.0), shaft_hz)
            out.append(f"balance quality (ISO 21940-11) {grade} at {60 * shaft_hz:.0f} rpm "
                       f"(e·Ω = {g:.3g} mm/s)")
    return out or ["note: nothing fitted"]


class _Fit:
    """One phase's ``~/fit`` call: asked once the diagnosis is confirmed, printed once."""

    def __init__(self, client) -> None:
        self.client, self.future, self.asked_at, self.lines = client, None, 0.0, None

    def ask(self) -> None:
        from rotorcm_msgs.srv import FitFaults

        self.asked_at = time.monotonic()
        try:
            if not self.client.service_is_ready():
                self.lines = ["note: fault size not estimated (the analyzer's ~/fit service "
                              "is not available)"]
                return
            self.future = self.client.call_async(FitFaults.Request(max_hypotheses=1))
        except Exception as exc:  # never let the fit break the demo
            self.lines = [f"note: fault size not estimated ({type(exc).__name__}: {exc})"]

    def poll(self, phase: Phase, shaft_hz: float) -> list[str] | None:
        """The lines to print, once (None until the answer is there)."""
        if self.lines is not None or self.future is None or not self.future.done():
            return None
        try:
            self.lines = fit_lines(self.future.result(), phase, shaft_hz)
        except Exception as exc:  # a failed call or an odd answer: a note
            self.lines = [f"note: fault size not estimated ({type(exc).__name__}: {exc})"]
        return self.lines

    def give_up(self) -> list[str]:
        self.lines = [f"note: fault size not estimated (the fit asked "
                      f"{time.monotonic() - self.asked_at:.0f} s ago has not answered)"
                      if self.future is not None else
                      "note: fault size not estimated (the diagnosis was not confirmed)"]
        return self.lines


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
    from rotorcm.bag.keys import DEMO_KEY

    why = None if args.force else replaceable_bag(args.out, marker=DEMO_KEY)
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


def _top(watcher: _Watcher) -> str:
    """Fault type of the newest report's top hypothesis ("" without one)."""
    with watcher.lock:
        report = watcher.report
    return report.hypotheses[0].fault_type if report is not None and report.hypotheses else ""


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
    from rotorcm.apps.analyzer_main import SIMULATOR
    from rotorcm.apps.cli._output import remove_replaced
    from rotorcm.bag import BagReader, describe
    from rotorcm.bag.keys import DEMO_KEY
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
    finals: list[tuple[Phase, object, list[str]]] = []
    tty = sys.stdout.isatty()
    with tempfile.TemporaryDirectory(prefix="rotorcm_demo_") as tmp, RosGraph() as graph:
        try:
            machine = str(write_demo_machine(Path(tmp) / "machine.toml", shaft_hz))
            ana_params.append(Parameter("machine_file", value=machine))
        except Exception as exc:  # no size then, the demo goes on
            print(f"  note: no machine model for the fault size ({exc})")
        sim = graph.add(RotorSimNode(context=graph.context, parameter_overrides=sim_params))
        analyzer = graph.add(FaultAnalyzerNode(context=graph.context,
                                               parameter_overrides=ana_params,
                                               forward_model=SIMULATOR))
        recorder = graph.add(Recorder(out, context=graph.context, topics=[
            "vibration/displacement", "vibration/velocity", "shaft/reference",
            "analysis/fault_report", "/diagnostics"],
            custom_data={DEMO_KEY: "live demo: " + " -> ".join(p.truth for p in PHASES)}))
        watch_node = graph.node("demo_watcher")
        watcher = _Watcher(watch_node)
        from rotorcm_msgs.srv import FitFaults

        fit_client = watch_node.create_client(
            FitFaults, f"{analyzer.get_fully_qualified_name()}/fit")
        t0 = time.monotonic()
        half = args.duration_s / 2
        t_end = t0
        for i, phase in enumerate(PHASES):
            if i:
                res = sim.set_parameters([Parameter(k, value=v) for k, v in phase.params.items()])
                bad = [r.reason for r in res if not r.successful]
                if bad:
                    print(f"\nERROR: run-time parameter change rejected: {bad}", file=sys.stderr)
                    return 1
            print(f"\n[{time.monotonic() - t0:5.1f} s] injected: {phase.title}")
            t_start, t_end = time.monotonic(), t_end + half
            shown = ""
            fit = _Fit(fit_client)
            while time.monotonic() < t_end or (
                    fit.lines is None and fit.future is not None
                    and time.monotonic() < t_end + FIT_WAIT_S):
                line = watcher.line()
                stamp = f"  [{time.monotonic() - t0:5.1f} s] "
                if tty:  # one status line, rewritten in place
                    sys.stdout.write(f"\r{stamp}{line:<90.90s}")
                elif line != shown:  # a log or pipe: print changes only
                    sys.stdout.write(f"{stamp}{line}\n")
                shown = line
                if fit.future is None and fit.lines is None \
                        and time.monotonic() - t_start >= SETTLE_S \
                        and _top(watcher) == phase.truth \
                        and f"{phase.truth} confirmed" in line:
                    fit.ask()
                new_lines = fit.poll(phase, shaft_hz)
                if new_lines:
                    sys.stdout.write(("\n" if tty else "") + "".join(
                        f"{stamp}{text}\n" for text in new_lines))
                    shown = ""
                sys.stdout.flush()
                time.sleep(0.5)
            if fit.lines is None:
                text = fit.give_up()[0]
                print(("\n" if tty else "") + f"  [{time.monotonic() - t0:5.1f} s] {text}")
            t_end = max(t_end, time.monotonic())
            with watcher.lock:
                finals.append((phase, watcher.report, fit.lines or []))
        counts = recorder.stop()
    print("\n\nfinal diagnosis per phase (analyzer) vs injected truth:")
    ok = True
    for phase, report, sized in finals:
        top = report.hypotheses[0].fault_type if report is not None and report.hypotheses \
            else "healthy"
        hit = top == phase.truth
        ok &= hit
        print(f"  truth {phase.truth:22s} diagnosed {top:22s} {'OK' if hit else 'MISMATCH'}  "
              f"[{_hypotheses(report)}]")
        for text in sized:
            print(f"      {text}")
    print(f"\nrecorded {sum(counts.values())} messages to {out}\n")
    with BagReader(out) as reader:
        print(describe(reader))
    return 0 if ok else 3
