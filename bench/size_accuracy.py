"""Randomized fault-size benchmark: the model fit over the envelope of the diagnosis benchmark.

Draws scenarios as ``bench/diagnosis_accuracy.py`` does (:func:`rotorcm.apps.study.accuracy.
draw_scenarios`, the same machines, sizes, sensors and noise; healthy draws are skipped: they
have no size), simulates and analyses each (:func:`~rotorcm.apps.study.accuracy.run_scenario`)
and, where the analyzer named an injected fault among its two most confident hypotheses, fits
them as ``rotorcm analyze --fit`` does (:func:`rotorcm.apps.fit.fit_diagnosis`, the bag's own
simulator parameters as the machine model). Scored, per fitted hypothesis of a right type:

- the reported size within 20 % of the injected one (``|θ̂/θ − 1| ≤ 0.2``), over EVERY
  scored size, none left out: for a spall the reported size is its angular width (the
  ball drops into a spall deeper than its deflection and rides over the edges, so the
  response stops depending on depth while the entry/exit events fix the width, Sawalhi &
  Randall, MSSP 2008), so a deep spall no longer leaves the score;
- the injected size inside the reported 90 % interval (a one-sided bound: the truth on its
  side);
- printed apart, a spall's depth (the nuisance): how often the fit identifies it (a
  two-sided interval), how often it is a one-sided bound (``depth ≥ x``, the response
  saturates) and whether the truth is on the bound's side / inside the interval;
- the fit's wall time per bag (both hypotheses, one process per core).

For the confusions of issue #15 (a spall against waviness on the same race, unbalance against
excessive clearance), where the analyzer lists both the truth and its partner, both are
fitted and the misfit ranking (:func:`rotorcm.apps.fit.ranked`) is compared with the
analyzer's own order: how many it fixed, how many it broke.

The last line is ``size_within_20pct: X interval_coverage: Y fit_s_p95: Z`` (targets
≥ 0.90, ≥ 0.80, ≤ 5 s).

    .venv/bin/python bench/size_accuracy.py [--n 60] [--seed S] [--workers 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import os
import secrets
import sys
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from rotorcm.apps.fit import fit_diagnosis, ranked
from rotorcm.apps.study.accuracy import Scenario, draw_scenarios, run_scenario, scenario_params

#: the confusions of issue #15: a type and the one the line patterns mix it with
PARTNER = {
    "inner_race_defect": "inner_race_waviness", "inner_race_waviness": "inner_race_defect",
    "outer_race_defect": "outer_race_waviness", "outer_race_waviness": "outer_race_defect",
    "ball_defect": "ball_waviness", "ball_waviness": "ball_defect",
    "unbalance": "excessive_clearance", "excessive_clearance": "unbalance",
}
#: relative error counted as recovered
TOLERANCE = 0.2
#: slowest fits listed (the tail that sets fit_s_p95)
SLOWEST = 5


@dataclass
class Scored:
    """One fitted hypothesis of a right type (SI values)."""

    fault: str
    parameter: str
    truth: float
    value: float
    low: float
    high: float
    misfit: float
    identifiable: bool
    extra: dict[str, float] = field(default_factory=dict)
    #: a spall's depth beside its width: (truth, value, low, high, identifiable, bounded_below)
    depth: tuple[float, float, float, float, bool, bool] | None = None

    @property
    def within(self) -> bool:
        return abs(self.value / self.truth - 1.0) <= TOLERANCE

    @property
    def covered(self) -> bool:
        return self.low <= self.truth <= self.high


@dataclass
class Result:
    """What the worker sends back for one scenario."""

    scored: list[Scored] = field(default_factory=list)
    fit_s: float = float("nan")
    missed: list[str] = field(default_factory=list)  # right type, no size: why
    confusion: str = ""  # "fixed", "broke", "kept right", "kept wrong" or ""
    confusion_pair: str = ""
    error: str = ""


def _truth(sc: Scenario, parameter: str) -> float | None:
    """The injected value of ``parameter`` (the scenario's override, else the simulator's
    value for the scenario, e.g. a default spall width)."""
    if parameter in sc.overrides:
        return float(sc.overrides[parameter])
    try:
        return float(scenario_params(sc).get_param(parameter))  # type: ignore[arg-type]
    except (KeyError, AttributeError, TypeError, ValueError):
        return None


def _fit(sc: Scenario, d, blocks) -> Result:
    """Fit the top two hypotheses of the diagnosis ``d`` and score the right-typed ones."""
    res = Result()
    custom = {"rotorcm.sim_params": scenario_params(sc).as_flat_dict(),
              "rotorcm.model": "ball_bearing"}
    try:
        t0 = time.process_time()
        outcomes, notes = fit_diagnosis(d, blocks, custom)
        res.fit_s = time.process_time() - t0
        injected = set(sc.faults)
        for o in outcomes:
            t = o.hypothesis.type.value
            if t not in injected:
                continue
            if o.size is None:
                res.missed.append(f"{t}: {o.reason}")
                continue
            truth = _truth(sc, o.size.parameter)
            if truth is None:
                res.missed.append(f"{t}: no truth for {o.size.parameter}")
                continue
            extra = {f"{e.parameter} (truth {_truth(sc, e.parameter) or 0:.3g})": e.value
                     for e in o.nuisance}
            dep = o.depth
            depth = None
            if dep is not None:
                dt = _truth(sc, str(dep["parameter"]))
                depth = (float(dt or 0.0), float(dep["value"]), float(dep["low"]),  # type: ignore[arg-type]
                         float(dep["high"]), bool(dep["identifiable"]),  # type: ignore[arg-type]
                         bool(dep["bounded_below"]))
            res.scored.append(Scored(t, o.size.parameter, truth, o.size.value, o.size.low,
                                     o.size.high, o.size.misfit, o.size.identifiable, extra,
                                     depth))
        res.missed += [f"note: {n}" for n in notes]
        if len(sc.faults) == 1 and sc.faults[0] in PARTNER:
            res.confusion, res.confusion_pair = _confusion(sc, d, blocks, custom, outcomes)
    except Exception as exc:  # a benchmark records every failure
        res.error = f"{type(exc).__name__}: {exc}"
    return res


def _confusion(sc: Scenario, d, blocks, custom, outcomes) -> tuple[str, str]:
    """Effect of the misfit ranking on a truth and its #15 partner, both listed."""
    truth = sc.faults[0]
    partner = PARTNER[truth]
    types = [h.type.value for h in d.faults]
    if truth not in types or partner not in types:
        return "", ""
    pair = [h for h in d.faults if h.type.value in (truth, partner)]
    fitted = {o.hypothesis.type.value for o in outcomes}
    if not {truth, partner} <= fitted:  # one of them is beyond the top two: fit the pair
        outcomes, _ = fit_diagnosis(dataclasses.replace(d, faults=pair), blocks, custom)
    before = pair[0].type.value == truth
    after = ranked(pair, outcomes)[0].type.value == truth
    verdict = {(False, True): "fixed", (True, False): "broke", (True, True): "kept right",
               (False, False): "kept wrong"}[(before, after)]
    return verdict, f"{truth}/{partner}"


def _rate(xs: list[bool]) -> float:
    return float(np.mean(xs)) if xs else float("nan")


def evaluate(scenarios: list[Scenario], *, workers: int = 1, sample_rate_hz: float = 20000.0,
             progress: bool = False) -> tuple[list[str], dict[str, float]]:
    """Simulate, analyse and fit ``scenarios``; the report lines and the headline figures
    ``within`` (every scored size: a spall's is its width), ``within_all`` (the same, the
    one-sided bounds counted as misses), ``coverage``, ``bounds`` (fraction of one-sided bounds),
    ``fit_s_p95``, ``scored``, ``fixed`` and ``broke``."""
    t0 = time.perf_counter()
    run = functools.partial(run_scenario, sample_rate_hz=sample_rate_hz, on_diagnosis=_fit)
    outcomes = []
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for i, o in enumerate(pool.map(run, scenarios, chunksize=1), 1):
            outcomes.append(o)
            if progress and i % 10 == 0:
                print(f"  {i}/{len(scenarios)} scenarios, {time.perf_counter() - t0:.0f} s",
                      file=sys.stderr, flush=True)
    lines, figures = summarize(outcomes)
    lines[0] += f"; wall {time.perf_counter() - t0:.0f} s on {workers} workers"
    return lines, figures


def summarize(outcomes: list) -> tuple[list[str], dict[str, float]]:
    """The report lines and figures of :func:`evaluate` from the scenarios' outcomes
    (``run_scenario`` results whose ``extra`` is this benchmark's :class:`Result`): every
    scored size counts, a spall's width included whatever its depth."""
    scored: list[Scored] = []
    fit_s: list[float] = []
    timed: list[tuple[float, str]] = []  # (fit CPU s, scenario) of the scored fits
    per_type: dict[str, list[Scored]] = defaultdict(list)
    time_type: dict[str, list[float]] = defaultdict(list)
    conf: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    cases: list[str] = []
    for o in outcomes:
        r: Result | None = o.extra
        if o.error or r is None:
            cases.append(f"  failed: {o.scenario.describe()}: {o.error}")
            continue
        if r.error:
            cases.append(f"  fit failed: {o.scenario.describe()}: {r.error}")
            continue
        if r.confusion:
            conf[r.confusion_pair][r.confusion] += 1
        if not o.type_right or o.declinable:
            continue
        fit_s.append(r.fit_s)
        timed.append((r.fit_s, o.scenario.describe()))
        time_type[o.scenario.primary].append(r.fit_s)
        for sz in r.scored:
            scored.append(sz)
            per_type[sz.fault].append(sz)
            if not (sz.within and sz.covered):
                kind = ("bound " if not sz.identifiable else "") + \
                    ("" if sz.within else "off ") + ("" if sz.covered else "uncovered ")
                extra = "".join(f", {k} {v:.3g}" for k, v in sz.extra.items())
                cases.append(f"  {kind}{sz.fault} {sz.parameter}: truth {sz.truth:.3g}, fit "
                             f"{sz.value:.3g} [{sz.low:.3g}, {sz.high:.3g}] misfit "
                             f"{sz.misfit:.2f}{extra}; {o.scenario.describe()}")
        for m in r.missed:
            cases.append(f"  not fitted: {m}; {o.scenario.describe()}")
    right = [o for o in outcomes if o.type_right and not o.declinable and not o.error]
    ident = [sz for sz in scored if sz.identifiable]
    lines = [f"scenarios: {len(outcomes)} faulty, {len(right)} typed right (diagnosable), "
             f"{len(scored)} sizes scored, {len(scored) - len(ident)} of them one-sided bounds "
             f"of the reported size",
             "per fault type: n (bounds), within 20 %, interval coverage, "
             "fit CPU s p95 (top two)"]
    for t in sorted(per_type):
        rows = per_type[t]
        ts = time_type.get(t, [])
        p95 = float(np.percentile(ts, 95)) if ts else float("nan")
        nb = sum(not sz.identifiable for sz in rows)
        lines.append(f"  {t:22s} {len(rows):3d} ({nb})  "
                     f"{_rate([sz.within for sz in rows]):.2f}  "
                     f"{_rate([sz.covered for sz in rows]):.2f}  {p95:.2f}")
    lines.append(f"slowest fits (CPU s, of {len(timed)} timed):")
    lines += [f"  {t:6.2f}  {d}" for t, d in sorted(timed, reverse=True)[:SLOWEST]] or ["  none"]
    lines.append("misfit ranking on the issue-15 confusions (truth and partner both listed):")
    if not conf:
        lines.append("  none in this draw")
    for pair, c in sorted(conf.items()):
        lines.append(f"  {pair}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
    lines.append("cases off by > 20 %, outside their interval or not fitted:")
    lines += cases or ["  none"]
    deps = [sz.depth for sz in scored if sz.depth is not None]
    d_ident = [d for d in deps if d[4]]
    d_bound = [d for d in deps if d[5]]
    lines.append(
        f"spall depth (nuisance, not scored): {len(deps)} spalls, identified {len(d_ident)} "
        f"(within 20 % {_rate([abs(d[1] / d[0] - 1.0) <= TOLERANCE for d in d_ident if d[0]]):.2f}"
        f", truth inside {_rate([d[2] <= d[0] <= d[3] for d in d_ident]):.2f}), one-sided "
        f"'depth ≥ x' {len(d_bound)} (truth ≥ x {_rate([d[0] >= d[1] for d in d_bound]):.2f}), "
        f"other {len(deps) - len(d_ident) - len(d_bound)}")
    bounds = [not sz.identifiable for sz in scored]
    figures = {
        "within": _rate([sz.within for sz in scored]),
        "within_all": _rate([sz.within and sz.identifiable for sz in scored]),
        "coverage": _rate([sz.covered for sz in scored]),
        "bounds": _rate(bounds),
        "fit_s_p95": float(np.percentile(fit_s, 95)) if fit_s else float("nan"),
        "scored": float(len(scored)),
        "fixed": float(sum(c.get("fixed", 0) for c in conf.values())),
        "broke": float(sum(c.get("broke", 0) for c in conf.values())),
    }
    return lines, figures


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=60, help="faulty scenarios (default 60)")
    ap.add_argument("--seed", type=int, default=None, help="seed of the draw (default: new)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="processes (default: all cores)")
    ap.add_argument("--sample-rate", type=float, default=20000.0, help="sensor rate (Hz)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else secrets.randbelow(2**31)
    print(f"seed: {seed}  (repeat with --seed {seed})", flush=True)
    lines, fig = evaluate(faulty_scenarios(seed, args.n), workers=args.workers,
                          sample_rate_hz=args.sample_rate, progress=True)
    print("\n".join(lines))
    print(f"over every scored size (one-sided bounds counted as misses): within 20 % "
          f"{fig['within_all']:.3f}; one-sided bounds {fig['bounds']:.3f}; misfit ranking "
          f"fixed {fig['fixed']:.0f}, broke {fig['broke']:.0f}")
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"machine load at the end (1/5/15 min averages): {load[0]:.1f} {load[1]:.1f} "
          f"{load[2]:.1f} on {os.cpu_count()} cores (fit_s is the fit's CPU time per process)")
    print(f"size_within_20pct: {fig['within']:.3f} interval_coverage: {fig['coverage']:.3f} "
          f"fit_s_p95: {fig['fit_s_p95']:.2f}")
    return 0


def faulty_scenarios(seed: int, n: int) -> list[Scenario]:
    """The first ``n`` faulty scenarios of the diagnosis benchmark's draw of ``seed``."""
    return [s for s in draw_scenarios(seed, 4 * n + 20) if s.faults][:n]


if __name__ == "__main__":
    sys.exit(main())
