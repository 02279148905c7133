"""Confidence calibration: a documented, monotone map from a rule's score to the reported
confidence.

The rules score their evidence with the confidence law ``(1 − e^{−x/x0})(1 − e^{−c/c0})``
(:func:`~fault_analyzer_node.classify.confidence`). That score orders hypotheses well but is
not a probability: on randomized machines (``bench/diagnosis_accuracy.py``) hypotheses scored
0.9–1.0 were right about four times in five. The reported confidence is therefore
``c = g(T, E, score)``, a non-decreasing piecewise-linear map of the score for the hypothesis
type ``T`` and the evidence context ``E`` of the run (which quantities were measured, a
healthy baseline, journal probes: :class:`CalibrationContext`), fitted by isotonic regression
(pool-adjacent-violators) of "the hypothesis names an injected fault" on the score over
randomized draws with their own recorded seeds (``bench/fit_confidence_calibration.py``; the
provenance is stored with the map).

The maps are hierarchical, so that they generalise from a few hundred draws to fresh ones:

- the *pooled* map is fitted on every hypothesis;
- a type with at least ``min_type`` hypotheses gets its own isotonic fit, shrunk to the
  pooled map with the weight ``n_T / (n_T + prior)`` (``n_T`` its hypotheses, ``prior`` the
  strength of the parent in hypotheses): a type seen 40 times is half its own, half pooled;
- with a grouping (``group_by``: the hypothesis' rank in the report, top or not; a healthy
  baseline or not; …) the hierarchy is pooled → group → (type, group): a group with at
  least ``min_type`` hypotheses is shrunk the same way to the pooled map, a (type, group)
  cell to its group's map.

A convex combination of non-decreasing maps is non-decreasing, so every map is monotone: a
rule's stronger evidence never reads as less confident.

**Domain.** A map is the measured reliability of the rules on the population it was fitted
on: simulated machines whose records always hold the shaft-relative displacement of the
disc and journals, with the rotor model known. Its :attr:`ConfidenceMaps.domain` lists what
a run must have for the map to apply (``displacement``, ``rotor``); a run without it (a
measured accelerometer record such as CWRU, whose evidence passes a housing's transfer path
and structural resonances the rigid simulator has not, and whose unbalance is not measured
from a force balance) is outside the population and gets the rule scores, with the reason
(:meth:`ConfidenceMaps.applies`).

Which hypotheses are reported, and their order, are still decided on the score by the
arbitration (``report_confidence``), so the calibration changes no diagnosis, only the
confidence attached to it: the reliability of that rule at that score. (Two hypotheses of
different types may therefore be listed in score order with confidences in another order.)

References
----------
.. [1] B. Zadrozny, C. Elkan, "Transforming classifier scores into accurate multiclass
   probability estimates", KDD 2002 (isotonic calibration).
.. [2] C. Guo et al., "On calibration of modern neural networks", ICML 2017 (ECE over
   equal-width bins, reliability diagrams).
"""

from __future__ import annotations

import functools
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rotorcm.errors import ParameterError

__all__ = [
    "DEFAULT_MAP_PATH",
    "GROUPINGS",
    "CalibrationContext",
    "CalibrationRow",
    "ConfidenceCalibration",
    "ConfidenceMaps",
    "default_calibration",
    "ece_noise_floor",
    "expected_calibration_error",
]

#: the fitted map shipped with the analyzer (with its provenance)
DEFAULT_MAP_PATH = Path(__file__).with_name("confidence_calibration.json")

#: what a run needs for the shipped maps to apply: the fitting population's records
DEFAULT_DOMAIN = ("displacement", "rotor")


@dataclass(frozen=True, slots=True)
class CalibrationContext:
    """The evidence a run's hypotheses rest on (the key of the context maps).

    Attributes
    ----------
    sensors : str
        Measured quantities, letters in the order ``d`` (displacement), ``v`` (velocity),
        ``a`` (acceleration), e.g. ``"dv"``.
    baseline : bool
        A healthy baseline of the same machine was given.
    journal : bool
        Journal probes (DC-coupled, from the housing centre) were given.
    rotor : bool
        The rotor model (disc mass, shaft law) was known.
    """

    sensors: str = "d"
    baseline: bool = False
    journal: bool = False
    rotor: bool = True

    def __post_init__(self) -> None:
        if (not isinstance(self.sensors, str) or not self.sensors
                or "".join(c for c in "dva" if c in self.sensors) != self.sensors):
            raise ParameterError("sensors", self.sensors,
                                 "letters of 'dva' in that order, at least one")

    @property
    def key(self) -> str:
        """``sensors[+baseline][+journal][-rotor]``, e.g. ``"dv+baseline"``."""
        return (self.sensors + ("+baseline" if self.baseline else "")
                + ("+journal" if self.journal else "") + ("" if self.rotor else "-rotor"))

    @classmethod
    def from_key(cls, key: str) -> CalibrationContext:
        """The context of :attr:`key`."""
        sensors = key.split("+")[0].removesuffix("-rotor")
        return cls(sensors, "+baseline" in key, "+journal" in key, not key.endswith("-rotor"))


def _rank_group(c: CalibrationContext, k: int) -> str:
    return "top" if k == 0 else "other"


def _baseline_group(c: CalibrationContext, k: int) -> str:
    return "baseline" if c.baseline else "no baseline"


#: groupings a map can be conditioned on: name → group of (context, rank), the rank being
#: the hypothesis' place in the report (0 = the top hypothesis)
GROUPINGS: dict[str, Any] = {
    "none": lambda c, k: "",
    "rank": _rank_group,
    "baseline": _baseline_group,
    "rank+baseline": lambda c, k: f"{_rank_group(c, k)}, {_baseline_group(c, k)}",
    "journal": lambda c, k: "journal" if c.journal else "no journal",
    "sensors": lambda c, k: c.sensors,
}


@dataclass(frozen=True, slots=True)
class CalibrationRow:
    """One reported hypothesis of a fitting draw.

    Attributes
    ----------
    fault_type : str
        Its type (``FaultType`` value).
    score : float
        The rule's score (0–1).
    right : bool
        It names an injected fault type.
    context : str
        :attr:`CalibrationContext.key` of the run.
    rank : int
        Place in the run's report (0 = the top hypothesis).
    """

    fault_type: str
    score: float
    right: bool
    context: str = "d"
    rank: int = 0


def expected_calibration_error(confidences: Sequence[float] | np.ndarray,
                               right: Sequence[bool] | np.ndarray, bins: int = 10) -> float:
    """ECE: ``Σ_b n_b/N · |right_b − confidence_b|`` over equal-width confidence bins
    ``[b/bins, (b+1)/bins)`` (the last one closed), as the benchmark's reliability table [2]_.
    """
    c = np.asarray(confidences, float)
    r = np.asarray(right, float)
    if c.size == 0:
        return 0.0
    ece = 0.0
    for b in range(bins):
        m = (c >= b / bins) & ((c < (b + 1) / bins) if b < bins - 1 else (c <= 1.0))
        if m.any():
            ece += m.sum() / c.size * abs(float(r[m].mean()) - float(c[m].mean()))
    return ece if math.isfinite(ece) else 0.0


def ece_noise_floor(confidences: Sequence[float], bins: int = 10, draws: int = 200,
                    seed: int = 0) -> tuple[float, float]:
    """Mean and standard deviation of the ECE a *perfectly* calibrated map would score at
    these confidences: each hypothesis right with probability its confidence (``draws``
    seeded Bernoulli resamplings). The binned ECE of a finite sample is never 0; a measured
    ECE within about one standard deviation of this mean is all the sample can resolve."""
    c = np.asarray(confidences, float)
    if c.size == 0:
        return 0.0, 0.0
    rng = np.random.default_rng(seed)
    e = [expected_calibration_error(c, rng.uniform(size=c.size) < c, bins)
         for _ in range(draws)]
    return float(np.mean(e)), float(np.std(e))


@dataclass(frozen=True, slots=True)
class ConfidenceCalibration:
    """A non-decreasing piecewise-linear map score → confidence on [0, 1].

    Attributes
    ----------
    scores : tuple of float
        Knots (increasing, in [0, 1]).
    confidences : tuple of float
        Map values at the knots (non-decreasing, in [0, 1]); constant beyond the end knots.
    provenance : mapping
        Where the map came from (script, seed, draws, date, commit, method, hypotheses).
    """

    scores: tuple[float, ...]
    confidences: tuple[float, ...]
    provenance: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        s, c = np.asarray(self.scores, float), np.asarray(self.confidences, float)
        if s.size == 0 or s.size != c.size:
            raise ParameterError("calibration knots", (len(self.scores), len(self.confidences)),
                                 "as many confidences as scores, at least one")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(c))):
            raise ParameterError("calibration knots", self.scores, "finite values")
        if np.any(np.diff(s) <= 0) or s[0] < 0 or s[-1] > 1:
            raise ParameterError("calibration scores", self.scores, "increasing, in [0, 1]")
        if np.any(np.diff(c) < 0) or c[0] < 0 or c[-1] > 1:
            raise ParameterError("calibration confidences", self.confidences,
                                 "non-decreasing, in [0, 1] (a monotone map)")

    def __call__(self, score: float) -> float:
        """The calibrated confidence of a score in [0, 1]."""
        return float(np.interp(min(1.0, max(0.0, score)), self.scores, self.confidences))

    @classmethod
    def fit(cls, scores: Sequence[float], right: Sequence[bool], *, min_block: int = 20,
            smoothing: bool = True, provenance: Mapping[str, Any] | None = None
            ) -> ConfidenceCalibration:
        """Isotonic (pool-adjacent-violators) fit of ``right`` on ``scores``.

        Blocks hold at least ``min_block`` points (small blocks are pooled with a neighbour,
        so no knot rests on a handful of draws); each block's value is its frequency, Laplace
        smoothed ``(k + 1)/(n + 2)`` when ``smoothing`` (the pooled map; a child map is shrunk
        to its parent instead, :meth:`shrunk`), and its knot the mean score of the block.

        Raises
        ------
        ParameterError
            Fewer than ``min_block`` points, or inputs of different lengths.
        """
        s = np.asarray(scores, float)
        r = np.asarray(right, float)
        if s.size != r.size or s.size < min_block or min_block < 1:
            raise ParameterError("calibration data", s.size,
                                 f"≥ {min_block} (score, right) pairs of equal length")
        order = np.argsort(s, kind="stable")
        s, r = s[order], r[order]
        # initial blocks of min_block points (the last one takes the rest)
        edges = sorted({*range(0, s.size - min_block + 1, min_block), s.size})
        blocks = [[float(r[a:b].sum()), b - a, float(s[a:b].sum())]
                  for a, b in itertools.pairwise(edges)]
        merged: list[list[float]] = []
        for blk in blocks:  # pool adjacent violators of monotonicity
            merged.append(blk)
            while len(merged) > 1 and (merged[-2][0] / merged[-2][1]
                                       >= merged[-1][0] / merged[-1][1]):
                k, n, t = merged.pop()
                merged[-1] = [merged[-1][0] + k, merged[-1][1] + n, merged[-1][2] + t]
        knots = [min(1.0, max(0.0, t / n)) for _, n, t in merged]
        vals = [(k + 1) / (n + 2) if smoothing else k / n for k, n, _ in merged]
        vals = list(np.maximum.accumulate(vals))  # smoothing may not break monotonicity
        # equal mean scores of two blocks (ties): keep one knot, the later (larger) value
        uniq: dict[float, float] = {}
        for x, v in zip(knots, vals, strict=True):
            uniq[x] = v
        return cls(tuple(uniq), tuple(uniq.values()), dict(provenance or {}))

    def shrunk(self, parent: ConfidenceCalibration, weight: float) -> ConfidenceCalibration:
        """``weight · self + (1 − weight) · parent`` on the union of the knots (monotone).

        Raises
        ------
        ParameterError
            ``weight`` outside [0, 1].
        """
        if not 0.0 <= weight <= 1.0:
            raise ParameterError("shrinkage weight", weight, "[0, 1]")
        knots = sorted({*self.scores, *parent.scores})
        vals = [min(1.0, weight * self(x) + (1.0 - weight) * parent(x)) for x in knots]
        vals = list(np.maximum.accumulate(vals))  # rounding may not break monotonicity
        return ConfidenceCalibration(tuple(knots), tuple(vals), dict(self.provenance))

    def as_json(self) -> dict[str, Any]:
        """``{scores, confidences, provenance}``."""
        return {"scores": [round(x, 6) for x in self.scores],
                "confidences": [round(x, 6) for x in self.confidences],
                "provenance": dict(self.provenance)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ConfidenceCalibration:
        """The map of :meth:`as_json`."""
        return cls(tuple(float(x) for x in data["scores"]),
                   tuple(float(x) for x in data["confidences"]),
                   dict(data.get("provenance", {})))

    def expected_calibration_error(self, scores: Sequence[float], right: Sequence[bool],
                                   bins: int = 10) -> float:
        """ECE of the calibrated confidences of ``scores`` against ``right``
        (:func:`expected_calibration_error`)."""
        return expected_calibration_error([self(x) for x in scores], right, bins)


@dataclass(frozen=True, slots=True)
class ConfidenceMaps:
    """The pooled map, maps per fault type, per group and per (type, group), and the domain.

    Lookup of a hypothesis of type ``T`` in group ``g``: the ``T|g`` map, else the group's
    map ``g``, else (no grouping) the type's map, else the pooled map.

    Attributes
    ----------
    pooled : ConfidenceCalibration
    by_type : mapping
        Fault-type value (``"unbalance"`` …) → its map (shrunk to ``pooled``); used without a
        grouping.
    provenance : mapping
    by_group : mapping
        ``"<group>"`` → the group's map (shrunk to ``pooled``) and ``"<type>|<group>"`` →
        the type's map within the group (shrunk to the group's map).
    group_by : str
        Key of :data:`GROUPINGS` (``"none"``: no group maps).
    domain : tuple of str
        What a run must have for the maps to apply: ``displacement`` (a displacement
        record), ``rotor`` (the rotor model). Empty: every run.
    """

    pooled: ConfidenceCalibration
    by_type: Mapping[str, ConfidenceCalibration] = field(default_factory=dict)
    provenance: Mapping[str, Any] = field(default_factory=dict)
    by_group: Mapping[str, ConfidenceCalibration] = field(default_factory=dict)
    group_by: str = "none"
    domain: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.group_by not in GROUPINGS:
            raise ParameterError("group_by", self.group_by, ", ".join(GROUPINGS))
        bad = [d for d in self.domain if d not in DEFAULT_DOMAIN]
        if bad:
            raise ParameterError("domain", self.domain, f"a subset of {DEFAULT_DOMAIN}")

    def group(self, context: CalibrationContext | str | None, rank: int = 0) -> str:
        """The group of a hypothesis at ``rank`` in a run of ``context`` (a key or a
        context; None: no group)."""
        if context is None or self.group_by == "none":
            return ""
        ctx = (CalibrationContext.from_key(context) if isinstance(context, str) else context)
        return str(GROUPINGS[self.group_by](ctx, rank))

    def map_of(self, fault_type: str, context: CalibrationContext | str | None = None,
               rank: int = 0) -> ConfidenceCalibration:
        """The map that serves a hypothesis (see the class docstring)."""
        g = self.group(context, rank)
        if g:
            m = self.by_group.get(f"{fault_type}|{g}") or self.by_group.get(g)
            if m is not None:
                return m
        return self.by_type.get(fault_type, self.pooled)

    def __call__(self, fault_type: str, score: float,
                 context: CalibrationContext | str | None = None, rank: int = 0) -> float:
        """Calibrated confidence of a hypothesis of ``fault_type`` (its value) and score,
        at ``rank`` in the report of a run of ``context``."""
        return self.map_of(fault_type, context, rank)(score)

    def applies(self, context: CalibrationContext) -> str:
        """Why the maps do not apply to a run of ``context`` ("" when they do)."""
        if "displacement" in self.domain and "d" not in context.sensors:
            return ("no displacement record: the calibration population's records all hold "
                    "the shaft displacement")
        if "rotor" in self.domain and not context.rotor:
            return "no rotor model: the calibration population's rotor was known"
        return ""

    @classmethod
    def fit(cls, rows: Sequence[CalibrationRow], *, min_block: int = 20, min_type: int = 40,
            prior: float = 40.0, group_by: str = "none",
            domain: Sequence[str] = DEFAULT_DOMAIN,
            provenance: Mapping[str, Any] | None = None) -> ConfidenceMaps:
        """Hierarchical isotonic fit (see the module docstring).

        Parameters
        ----------
        rows : sequence of CalibrationRow
        min_block : int
            Fewest hypotheses per isotonic block.
        min_type : int
            Fewest hypotheses of a type, a group, a (type, group) cell for a map of its own.
        prior : float
            Strength of the parent map, in hypotheses: a child fitted on ``n`` gets the
            weight ``n / (n + prior)``.
        group_by : str
            Grouping (:data:`GROUPINGS`): pooled → group → (type, group); ``"none"``:
            pooled → type.
        domain : sequence of str
            :attr:`domain` of the maps.

        Raises
        ------
        ParameterError
            Fewer than ``min_block`` rows, a bad option.
        """
        if group_by not in GROUPINGS:
            raise ParameterError("group_by", group_by, ", ".join(GROUPINGS))
        if prior < 0 or not math.isfinite(prior):
            raise ParameterError("prior", prior, "a finite value ≥ 0 (hypotheses)")
        if min_type < min_block:
            raise ParameterError("min_type", min_type, f"≥ min_block = {min_block}")
        rows = list(rows)

        def child(sel: Sequence[CalibrationRow], parent: ConfidenceCalibration
                  ) -> ConfidenceCalibration:
            own = ConfidenceCalibration.fit([r.score for r in sel], [r.right for r in sel],
                                            min_block=min_block, smoothing=False)
            m = own.shrunk(parent, len(sel) / (len(sel) + prior))
            return ConfidenceCalibration(m.scores, m.confidences, {"hypotheses": len(sel)})

        def cells(sel: Sequence[CalibrationRow], key: Any) -> dict[str, list[CalibrationRow]]:
            out: dict[str, list[CalibrationRow]] = {}
            for r in sel:
                out.setdefault(key(r), []).append(r)
            return {k: v for k, v in sorted(out.items()) if len(v) >= min_type}

        pooled = ConfidenceCalibration.fit([r.score for r in rows], [r.right for r in rows],
                                           min_block=min_block)
        by_type = {ft: child(sel, pooled)
                   for ft, sel in cells(rows, lambda r: r.fault_type).items()}
        by_group: dict[str, ConfidenceCalibration] = {}
        if group_by != "none":
            probe = cls(pooled, group_by=group_by)
            for g, sel in cells(rows, lambda r: probe.group(r.context, r.rank)).items():
                by_group[g] = child(sel, pooled)
                for ft, cell in cells(sel, lambda r: r.fault_type).items():
                    by_group[f"{ft}|{g}"] = child(cell, by_group[g])
        return cls(pooled, by_type, dict(provenance or {}), by_group, group_by, tuple(domain))

    def expected_calibration_error(self, rows: Sequence[CalibrationRow],
                                   bins: int = 10) -> float:
        """ECE of the calibrated confidences of ``rows`` (:func:`expected_calibration_error`)."""
        return expected_calibration_error(
            [self(r.fault_type, r.score, r.context, r.rank) for r in rows],
            [r.right for r in rows], bins)

    def as_json(self) -> dict[str, Any]:
        """``{version, pooled, by_type, by_group, group_by, domain, provenance}``."""
        return {"version": 2, "pooled": self.pooled.as_json(),
                "by_type": {k: v.as_json() for k, v in self.by_type.items()},
                "by_group": {k: v.as_json() for k, v in self.by_group.items()},
                "group_by": self.group_by, "domain": list(self.domain),
                "provenance": dict(self.provenance)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ConfidenceMaps:
        """The maps of :meth:`as_json` (a version-1 file, without groups and domain, too)."""
        return cls(ConfidenceCalibration.from_json(data["pooled"]),
                   {k: ConfidenceCalibration.from_json(v)
                    for k, v in data.get("by_type", {}).items()},
                   dict(data.get("provenance", {})),
                   {k: ConfidenceCalibration.from_json(v)
                    for k, v in data.get("by_group", {}).items()},
                   str(data.get("group_by", "none")), tuple(data.get("domain", ())))


@functools.lru_cache(maxsize=1)
def default_calibration() -> ConfidenceMaps | None:
    """The shipped maps (:data:`DEFAULT_MAP_PATH`), None when there are none (scores are then
    reported as they are)."""
    if not DEFAULT_MAP_PATH.is_file():
        return None
    return ConfidenceMaps.from_json(json.loads(DEFAULT_MAP_PATH.read_text("utf-8")))
