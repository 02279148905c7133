"""Motion-type benchmark: the analyzer's call on short windows against a long run's truth.

For each scenario of the diagnosis benchmark's draw (:func:`rotorcm.apps.study.accuracy.
draw_scenarios`: three bearing geometries, 600–6000 rpm, gaps 5–25 µm, residual unbalance,
every fault from barely visible to severe, including large clearances and waviness that go
subharmonic, quasi-periodic or chaotic), with :data:`BALANCED_SHARE` of the machines
without residual unbalance (:func:`draw_motion_scenarios`: a balanced rotor on a healthy or
outer-wavy bearing is forced at T_vc only and runs period-1 or bifurcates from it, the
periodic side of the motion envelope, which the draw's residual unbalance of 0–10 µm turns
into tori almost always), :func:`run_motion_scenario`

1. simulates the ball-bearing rotor from static equilibrium, discards the transient
   (max(200 turns, 1 s), the sweeps' rule of docs/model.md §5), then keeps a reference run
   of at least :data:`REF_TURNS` turns and :data:`N_WINDOWS` analyzer windows;
2. advances a perturbed twin in lockstep and renormalizes it every
   :data:`LYAPUNOV_TURNS` turns (Benettin), giving the largest Lyapunov exponent;
3. classifies the reference run from first principles
   (:func:`~rotorcm.apps.study.motion_truth.classify_reference`: exact return of the
   simulator's own states at the once-per-turn and once-per-VC sections; positive
   exponent; the line set of ``f_s`` and ``f_vc`` reported beside);
4. cuts :data:`N_WINDOWS` consecutive, disjoint windows of the analyzer's default length
   (``window_s`` of ``fault_analyzer_node``, Welch segment ``spectrum_segment_s``) from the
   start of the kept run, adds the scenario's sensor noise (a fraction of each channel's
   RMS, as the diagnosis benchmark draws it) and takes the analyzer's motion call of each
   (:func:`fault_analyzer_node.analysis.analyze` on the displacement record, from which the
   analyzer takes its motion type whatever the sensor set).

:func:`summarize_motion` prints the confusion matrix truth × call of the first window, the
agreement, and for these stationary runs the share of consecutive window pairs whose calls
agree. No threshold of the analyzer is fitted here: this module only measures.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotorcm.apps.study.accuracy import GEOMETRIES, Scenario, draw_scenarios, scenario_params
from rotorcm.apps.study.motion_truth import (
    Truth,
    classify_reference,
    largest_lyapunov,
    line_set_fraction,
    lyapunov_resolution,
)

__all__ = [
    "LYAPUNOV_TURNS",
    "N_WINDOWS",
    "REF_TURNS",
    "MotionOutcome",
    "analyzer_windows",
    "draw_motion_scenarios",
    "run_motion_scenario",
    "summarize_motion",
]

#: share of the draws (without an unbalance fault) whose residual unbalance is set to 0
BALANCED_SHARE = 0.3
#: shortest reference run (shaft turns after the transient): ≥ 400 sections, 25 returns of
#: the longest tested period (16)
REF_TURNS = 400
#: consecutive disjoint analyzer windows per run (3 consecutive pairs)
N_WINDOWS = 4
#: renormalization interval of the Lyapunov twin (shaft turns): growth e^(λ·5) stays linear
#: from d0 for λ up to ~2/turn
LYAPUNOV_TURNS = 5
#: twin separations after each renormalization, relative to the orbit size (–): far above
#: the integration noise of the reference run (~1e-6 of the orbit with REFERENCE_TOLERANCES;
#: a perturbation changes the adaptive step sequence, so the twins' integration errors do
#: not cancel) and far below the attractor's size. A positive exponent must hold at both: a
#: separation driven by integration noise reads an exponent that falls by ln(10)/interval
#: per decade of d0, a dynamical one does not depend on d0
LYAPUNOV_D0 = (1e-4, 1e-3)
#: integrator tolerances of the reference run (rtol, atol_m, atol_m_per_s): 100× tighter than
#: the simulator's defaults (docs/model.md §5), for the exact return and the twins
REFERENCE_TOLERANCES = (1e-10, 1e-14, 1e-11)
#: leading renormalization intervals left out of the Lyapunov mean (alignment)
_LYAP_DISCARD = 10


def draw_motion_scenarios(seed: int, n: int) -> list[Scenario]:
    """The diagnosis draw ``draw_scenarios(seed, n)`` with :data:`BALANCED_SHARE` of the
    machines whose condition has no unbalance fault balanced (residual unbalance 0), chosen
    by ``np.random.default_rng((seed, 15))``."""
    rng = np.random.default_rng((seed, 15))
    out = []
    for sc in draw_scenarios(seed, n):
        if rng.uniform() < BALANCED_SHARE and "unbalance" not in sc.faults:
            sc = dataclasses.replace(sc, residual_m=0.0)
        out.append(sc)
    return out


def _node_default(name: str) -> float:
    from fault_analyzer_node.node_params import SPECS

    return float(next(s.default for s in SPECS if s.name == name))


def analyzer_windows() -> tuple[float, float]:
    """``(window_s, spectrum_segment_s)`` defaults of ``fault_analyzer_node`` (s)."""
    return _node_default("window_s"), _node_default("spectrum_segment_s")


@dataclass
class MotionOutcome:
    """Result of one scenario.

    Attributes
    ----------
    scenario : Scenario
    truth : Truth or None
        Reference-run truth (None when the run failed).
    calls : list of str
        Analyzer motion labels of the consecutive windows.
    turns : float
        Shaft turns of the reference run.
    wall_s : float
        Wall time (s).
    error : str
        Exception text when the scenario failed ("" otherwise).
    """

    scenario: Scenario
    truth: Truth | None = None
    calls: list[str] = field(default_factory=list)
    turns: float = 0.0
    wall_s: float = 0.0
    error: str = ""

    @property
    def agrees(self) -> bool:
        """The first window's call equals the truth."""
        return bool(self.truth is not None and self.calls and self.calls[0] == self.truth.label)

    @property
    def consecutive(self) -> tuple[int, int]:
        """``(agreeing consecutive pairs, pairs)``."""
        pairs = list(zip(self.calls, self.calls[1:], strict=False))
        return sum(a == b for a, b in pairs), len(pairs)


def _concat(chunks: list) -> Any:
    """One SimChunk from consecutive chunks of one rotor."""
    first = chunks[0]
    cat = {name: np.concatenate([getattr(c, name) for c in chunks], axis=axis)
           for name, axis in (("displacement", 1), ("velocity", 1), ("shaft_angle_rad", 0),
                              ("keyphasor_s", 0), ("keyphasor_states", 0), ("vc_s", 0),
                              ("vc_states", 0))}
    return dataclasses.replace(first, acceleration=None, bearing_force=None, **cat)


def _window(chunk, start: int, n: int):
    """Samples ``start … start + n`` of a SimChunk as a SimChunk (keyphasors inside)."""
    fs = chunk.sample_rate_hz
    t0 = (chunk.first_sample_index + start) / fs
    t1 = (chunk.first_sample_index + start + n) / fs
    kp = (chunk.keyphasor_s >= t0) & (chunk.keyphasor_s < t1)
    before = int(np.count_nonzero(chunk.keyphasor_s < t0))
    return dataclasses.replace(
        chunk, first_sample_index=chunk.first_sample_index + start,
        displacement=chunk.displacement[:, start:start + n],
        velocity=chunk.velocity[:, start:start + n],
        shaft_angle_rad=chunk.shaft_angle_rad[start:start + n],
        keyphasor_s=chunk.keyphasor_s[kp], keyphasor_states=chunk.keyphasor_states[kp],
        first_revolution_index=chunk.first_revolution_index + before)


def reference_run(sc: Scenario, *, sample_rate_hz: float, duration_s: float,
                  lyapunov_s: float) -> tuple[Any, float, float]:
    """Kept run of the scenario (one SimChunk of at least ``duration_s``, the transient
    discarded, with its once-per-turn and once-per-VC section states), the largest Lyapunov
    exponent of its perturbed twins over the first ``lyapunov_s`` and the exponent's
    resolution (both 1/turn)."""
    from rotor_sim_node.ball_rotor import BallBearingRotor

    rtol, atol_m, atol_v = REFERENCE_TOLERANCES
    params = scenario_params(sc, faulty=True).with_updates(rtol=rtol, atol_m=atol_m,
                                                             atol_m_per_s=atol_v)
    rotor = BallBearingRotor(params, sample_rate_hz=sample_rate_hz)
    f_s = sc.speed_hz
    n_discard = round(max(1.0, 200 / f_s) * sample_rate_hz)
    while n_discard > 0:
        k = min(1 << 16, n_discard)
        rotor.advance(k)
        n_discard -= k
    twins = [copy.deepcopy(rotor) for _ in LYAPUNOV_D0]
    per = max(1, round(LYAPUNOV_TURNS / f_s * sample_rate_hz))
    n_int = max(_LYAP_DISCARD + 1, math.ceil(lyapunov_s * sample_rate_hz / per))
    omega = 2 * math.pi * f_s
    n_q = rotor.state.size // 2
    weights = np.concatenate([np.ones(n_q), np.full(n_q, 1.0 / omega)])
    # the separations are set against the size of the motion in a first interval, which the
    # twins run in lockstep
    chunks = [rotor.advance(per)]
    for t in twins:
        t.advance(per)
    first = chunks[0]
    size = max(1e-12, float(np.sqrt(np.sum(np.var(first.displacement, axis=1))
                                    + np.sum(np.var(first.velocity / omega, axis=1)))))

    def advance(twin_starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        chunks.append(rotor.advance(per))
        ends = []
        for t, z in zip(twins, twin_starts, strict=True):
            t.set_state(z)
            t.advance(per)
            ends.append(t.state)
        return rotor.state, np.array(ends)

    exps = largest_lyapunov(advance, rotor.state, n_intervals=n_int,
                            d0=[d * size for d in LYAPUNOV_D0], weights=weights,
                            discard=_LYAP_DISCARD)
    turns_per_interval = per / sample_rate_hz * f_s
    # a positive exponent must hold at every d0 (the smallest is the one noise inflates)
    lam = float(np.min(exps)) / turns_per_interval
    rest = round(duration_s * sample_rate_hz) - sum(c.n_samples for c in chunks)
    if rest > 0:
        chunks.append(rotor.advance(rest))
    return (_concat(chunks), lam,
            lyapunov_resolution(n_int, _LYAP_DISCARD) / turns_per_interval)


def truth_of(chunk, lam: float, lam_min: float, vc_hz: float) -> Truth:
    """:func:`classify_reference` of a kept run: sections ``[q, q̇/ω]`` once per turn and
    once per VC period, orbit size of the same coordinates."""
    omega = 2 * math.pi * chunk.shaft_speed_hz
    n_q = chunk.displacement.shape[0]
    w = np.concatenate([np.ones(n_q), np.full(n_q, 1.0 / omega)])
    scale = float(np.sqrt(np.sum(np.var(chunk.displacement, axis=1))
                          + np.sum(np.var(chunk.velocity / omega, axis=1))))
    frac = line_set_fraction(chunk.displacement, chunk.sample_rate_hz,
                             (chunk.shaft_speed_hz, vc_hz),
                             fmax_hz=max(6 * vc_hz, 20 * chunk.shaft_speed_hz))
    return classify_reference([chunk.keyphasor_states * w, chunk.vc_states * w],
                              max(scale, 1e-300), lyapunov_per_turn=lam, lyapunov_min=lam_min,
                              line_fraction=frac)


def run_motion_scenario(sc: Scenario, *, sample_rate_hz: float = 20000.0,
                        n_windows: int = N_WINDOWS, ref_turns: int = REF_TURNS,
                        window_s: float | None = None) -> MotionOutcome:
    """Simulate, classify the truth and take the analyzer's calls (never raises: failures
    become ``error``). ``window_s`` overrides the analyzer's default window (s), e.g. to
    find the window a motion type needs; its Welch segment stays the default (or the
    window, when shorter)."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from rotor_sim_node.chunk import chunk_to_records
    from rotorcm.bearings import load_preset

    t0 = time.perf_counter()
    out = MotionOutcome(sc)
    try:
        default_s, segment_s = analyzer_windows()
        window_s = default_s if window_s is None else float(window_s)
        duration = max(ref_turns / sc.speed_hz, n_windows * window_s)
        chunk, lam, lam_min = reference_run(sc, sample_rate_hz=sample_rate_hz,
                                            duration_s=duration,
                                            lyapunov_s=ref_turns / sc.speed_hz)
        preset, geo = GEOMETRIES[sc.geometry]
        bearing = load_preset(preset, **geo, radial_gap_m=sc.gap_m)
        out.truth = truth_of(chunk, lam, lam_min, bearing.frequencies(sc.speed_hz).vc_hz)
        out.turns = chunk.n_samples / sample_rate_hz * sc.speed_hz
        cfg = AnalyzerConfig(window_s=min(segment_s, window_s))
        rng = np.random.default_rng(sc.seed)
        n = round(window_s * sample_rate_hz)
        for i in range(n_windows):
            disp, _, shaft = chunk_to_records(_window(chunk, i * n, n), start_ns=0)
            x = np.asarray(disp.samples, dtype=np.float64)
            sigma = sc.noise_frac * np.std(x, axis=1, keepdims=True)
            block = dataclasses.replace(disp, samples=x + sigma * rng.standard_normal(x.shape))
            out.calls.append(analyze(block, bearing=bearing, shaft=shaft,
                                     config=cfg).motion.label)
    except Exception as exc:  # a benchmark records every failure
        out.error = f"{type(exc).__name__}: {exc}"
    out.wall_s = time.perf_counter() - t0
    return out


def _kind(label: str) -> str:
    return "periodic" if label.startswith("period-") else label


def summarize_motion(outcomes: Iterable[MotionOutcome]) -> tuple[list[str], dict[str, float]]:
    """Report lines (confusion truth × first-window call, the disagreements) and figures
    ``motion_agreement``, ``kind_agreement`` (periodic / quasi-periodic / chaotic only),
    ``consecutive_agreement``, ``n``, ``failed``."""
    outs = list(outcomes)
    ran = [o for o in outs if not o.error and o.truth is not None and o.calls]
    failed = [o for o in outs if o not in ran]
    lines: list[str] = []
    if failed:
        lines.append(f"scenarios that failed to run: {len(failed)}")
        lines += [f"  {o.scenario.describe()}: {o.error}" for o in failed[:10]]
    truths = sorted({o.truth.label for o in ran if o.truth}, key=_order)
    calls = sorted({o.calls[0] for o in ran} | set(truths), key=_order)
    width = max([len(t) for t in truths] + [len("truth \\ call")]) + 1
    cw = max(len(c) for c in calls) + 1 if calls else 4
    lines.append("motion confusion (rows: truth of the reference run; columns: the analyzer's "
                 "call on the first window):")
    head = "truth \\ call"
    lines.append(f"{head:<{width}s}" + "".join(f"{c:>{cw}s}" for c in calls)
                 + "   agree")
    for t in truths:
        row = [o for o in ran if o.truth and o.truth.label == t]
        cnt = Counter(o.calls[0] for o in row)
        lines.append(f"{t:<{width}s}" + "".join(f"{cnt.get(c, 0):{cw}d}" for c in calls)
                     + f"   {sum(o.agrees for o in row)}/{len(row)}")
    pairs = [o.consecutive for o in ran]
    n_pairs = sum(p[1] for p in pairs)
    agree_pairs = sum(p[0] for p in pairs)
    flips = Counter((a, b) for o in ran for a, b in zip(o.calls, o.calls[1:], strict=False)
                    if a != b)
    if flips:
        lines.append("consecutive windows that disagree: " + ", ".join(
            f"{a} -> {b} {k}" for (a, b), k in flips.most_common()))
    wrong = [o for o in ran if not o.agrees]
    if wrong:
        lines.append(f"disagreements ({len(wrong)}):")
        lines += [f"  {o.scenario.describe()}: truth {o.truth.label if o.truth else '?'} "
                  f"({o.truth.reason if o.truth else ''}); calls {', '.join(o.calls)}"
                  for o in wrong]
    figures = {
        "motion_agreement": float(np.mean([o.agrees for o in ran])) if ran else math.nan,
        "kind_agreement": (float(np.mean([_kind(o.calls[0]) == o.truth.kind for o in ran
                                          if o.truth])) if ran else math.nan),
        "consecutive_agreement": agree_pairs / n_pairs if n_pairs else math.nan,
        "n": float(len(ran)),
        "failed": float(len(failed)),
    }
    return lines, figures


def _order(label: str) -> tuple[int, int, str]:
    if label.startswith("period-"):
        return 0, int(label.split("-")[1]), label
    return {"quasi-periodic": 1, "chaotic": 2, "unknown": 3}.get(label, 4), 0, label
