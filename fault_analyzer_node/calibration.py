"""Confidence calibration: a documented, monotone map from a rule's score to the reported
confidence.

The rules score their evidence with the confidence law ``(1 − e^{−x/x0})(1 − e^{−c/c0})``
(:func:`~fault_analyzer_node.classify.confidence`). That score orders hypotheses well but is
not a probability: on randomized machines (``bench/diagnosis_accuracy.py``) hypotheses scored
0.9–1.0 were right about two times in three. The reported confidence is therefore
``c = g_T(score)`` with ``g_T`` a non-decreasing piecewise-linear map of the hypothesis
type ``T`` (the pooled map for types with few fitting data), fitted by isotonic
regression (pool-adjacent-violators) of "the hypothesis names an injected fault" on the
score, over randomized draws with their own recorded seed (``bench/fit_confidence_
calibration.py``; the provenance is stored with the map). Each ``g_T`` is monotone, so a
rule's stronger evidence never reads as less confident.

Which hypotheses are reported, and their order, are still decided on the score by the
arbitration (``report_confidence``), so the calibration changes no diagnosis, only the
confidence attached to it: the reliability of that rule at that score. (Two hypotheses of
different types may therefore be listed in score order with confidences in another order.)

References
----------
.. [1] B. Zadrozny, C. Elkan, "Transforming classifier scores into accurate multiclass
   probability estimates", KDD 2002 (isotonic calibration).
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

__all__ = ["DEFAULT_MAP_PATH", "ConfidenceCalibration", "ConfidenceMaps", "default_calibration"]

#: the fitted map shipped with the analyzer (with its provenance)
DEFAULT_MAP_PATH = Path(__file__).with_name("confidence_calibration.json")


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
        Where the map came from (script, seed, draws, date, commit, method).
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
            provenance: Mapping[str, Any] | None = None) -> ConfidenceCalibration:
        """Isotonic (pool-adjacent-violators) fit of ``right`` on ``scores``.

        Blocks hold at least ``min_block`` points (small blocks are pooled with a neighbour,
        so no knot rests on a handful of draws); each block's value is its Laplace-smoothed
        frequency ``(k + 1)/(n + 2)`` and its knot the mean score of the block.

        Raises
        ------
        ParameterError
            Fewer than ``min_block`` points, or inputs of different lengths.
        """
        s = np.asarray(scores, float)
        r = np.asarray(right, float)
        if s.size != r.size or s.size < min_block:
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
        knots = [t / n for _, n, t in merged]
        vals = [(k + 1) / (n + 2) for k, n, _ in merged]
        vals = list(np.maximum.accumulate(vals))  # smoothing may not break monotonicity
        return cls(tuple(knots), tuple(vals), dict(provenance or {}))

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
        """ECE of the calibrated confidences of ``scores`` against ``right`` (equal-width
        bins, as the benchmark's reliability table)."""
        c = np.array([self(x) for x in scores])
        r = np.asarray(right, float)
        ece = 0.0
        for b in range(bins):
            m = (c >= b / bins) & ((c < (b + 1) / bins) if b < bins - 1 else (c <= 1.0))
            if m.any():
                ece += m.sum() / c.size * abs(float(r[m].mean()) - float(c[m].mean()))
        return ece if math.isfinite(ece) else 0.0


@dataclass(frozen=True, slots=True)
class ConfidenceMaps:
    """One calibration map per fault type, the pooled map for the others.

    The rules differ in how often their evidence is shared by another cause (an unbalance
    torus, a spall's comb), so one score means different reliabilities for different types;
    a type is given its own map when the fit had at least ``2 × min_block`` of its
    hypotheses, else it uses the pooled map, fitted on the hypotheses of those other types.

    Attributes
    ----------
    pooled : ConfidenceCalibration
    by_type : mapping
        Fault-type value (``"unbalance"`` …) → its map.
    provenance : mapping
    """

    pooled: ConfidenceCalibration
    by_type: Mapping[str, ConfidenceCalibration] = field(default_factory=dict)
    provenance: Mapping[str, Any] = field(default_factory=dict)

    def __call__(self, fault_type: str, score: float) -> float:
        """Calibrated confidence of a hypothesis of ``fault_type`` (its value) and score."""
        return self.by_type.get(fault_type, self.pooled)(score)

    @classmethod
    def fit(cls, fault_types: Sequence[str], scores: Sequence[float], right: Sequence[bool],
            *, min_block: int = 20, provenance: Mapping[str, Any] | None = None
            ) -> ConfidenceMaps:
        """Pooled and per-type isotonic fits (:meth:`ConfidenceCalibration.fit`)."""
        t = list(fault_types)
        by_type = {}
        for ft in sorted(set(t)):
            idx = [i for i, x in enumerate(t) if x == ft]
            if len(idx) >= 2 * min_block:
                by_type[ft] = ConfidenceCalibration.fit([scores[i] for i in idx],
                                                        [right[i] for i in idx],
                                                        min_block=min_block)
        # the pooled map serves the types without a map of their own: fitted on them
        rest = [i for i, x in enumerate(t) if x not in by_type]
        if len(rest) < min_block:
            rest = list(range(len(t)))
        pooled = ConfidenceCalibration.fit([scores[i] for i in rest], [right[i] for i in rest],
                                           min_block=min_block)
        return cls(pooled, by_type, dict(provenance or {}))

    def expected_calibration_error(self, fault_types: Sequence[str], scores: Sequence[float],
                                   right: Sequence[bool], bins: int = 10) -> float:
        """ECE of the calibrated confidences (equal-width bins, as the benchmark's)."""
        c = [self(ft, x) for ft, x in zip(fault_types, scores, strict=True)]
        return ConfidenceCalibration((0.0, 1.0), (0.0, 1.0)).expected_calibration_error(
            c, right, bins)

    def as_json(self) -> dict[str, Any]:
        """``{pooled, by_type, provenance}``."""
        return {"pooled": self.pooled.as_json(),
                "by_type": {k: v.as_json() for k, v in self.by_type.items()},
                "provenance": dict(self.provenance)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ConfidenceMaps:
        """The maps of :meth:`as_json`."""
        return cls(ConfidenceCalibration.from_json(data["pooled"]),
                   {k: ConfidenceCalibration.from_json(v)
                    for k, v in data.get("by_type", {}).items()},
                   dict(data.get("provenance", {})))


@functools.lru_cache(maxsize=1)
def default_calibration() -> ConfidenceMaps | None:
    """The shipped maps (:data:`DEFAULT_MAP_PATH`), None when there are none (scores are then
    reported as they are)."""
    if not DEFAULT_MAP_PATH.is_file():
        return None
    return ConfidenceMaps.from_json(json.loads(DEFAULT_MAP_PATH.read_text("utf-8")))
