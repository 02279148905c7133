"""``rotorcm analyze DIR``: every bag of a directory diagnosed (and fitted) on the study engine.

Each bag is one task of :func:`rotorcm.apps.study.engine.run_groups` (serial, an embedded
local Dask cluster, or an existing scheduler: the ``--serial`` / ``--workers`` /
``--scheduler`` options of ``rotorcm trend add`` and ``rotorcm study run``), analysed exactly
as ``rotorcm analyze BAG`` does (:func:`rotorcm.apps.cli.analyze.diagnose`, the same options
for every bag). A bag that cannot be read or analysed gives a :class:`BagResult` with its
error, never an exception: the others are still done.

Output (``rotorcm analyze DIR --json``): one JSON object per line and bag, in completion
order, ``{"bag": PATH, ...}`` with the keys of ``rotorcm analyze BAG --json`` (``--fit``:
``size``, ``misfit``, ``fit_weight``, ``balance_quality``), or ``{"bag": PATH, "error":
"BagError: ..."}``. ``--out DIR`` also writes one file ``<bag name>.json`` per bag
(:func:`output_file`), never over an existing file unless ``--force``.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["AnalyzeJob", "BagResult", "evaluate_job", "is_bag", "is_bag_directory",
           "output_file", "result_of_bag"]


def is_bag(path: str | os.PathLike[str]) -> bool:
    """A bag: an ``.mcap`` file, or a directory with ``metadata.yaml`` or an ``.mcap`` file."""
    p = Path(path)
    return p.is_file() or (p / "metadata.yaml").is_file() or any(p.glob("*.mcap"))


def is_bag_directory(path: str | os.PathLike[str] | None) -> bool:
    """A directory that is not a bag itself (its bags: :func:`rotorcm.apps.trendwork.bag_files`)."""
    return path is not None and Path(path).is_dir() and not is_bag(path)


def output_file(out_dir: str | os.PathLike[str], bag: str | os.PathLike[str]) -> Path:
    """``<out_dir>/<bag name>.json`` (``run_3.mcap`` -> ``run_3.mcap.json``: a bag directory
    and an ``.mcap`` file of one stem do not collide)."""
    return Path(out_dir) / f"{Path(bag).name}.json"


@dataclass(frozen=True)
class AnalyzeJob:
    """One bag and the ``rotorcm analyze`` options it is analysed with (picklable).

    Attributes
    ----------
    bag : str
        Bag path.
    options : dict
        The parsed ``rotorcm analyze`` arguments (``argparse.Namespace`` fields; ``bag``
        is replaced by :attr:`bag`).
    """

    bag: str
    options: dict[str, Any] = field(default_factory=dict)

    def namespace(self) -> argparse.Namespace:
        """The arguments of ``rotorcm analyze`` for this bag alone."""
        return argparse.Namespace(**{**self.options, "bag": self.bag})


@dataclass(frozen=True)
class BagResult:
    """The outcome of one bag.

    Attributes
    ----------
    bag : str
        Bag path.
    result : dict or None
        ``rotorcm analyze --json`` contract (None when the bag failed).
    summary : str
        One line: the top hypothesis with its fitted size, healthy, or no verdict.
    error : str
        ``"<ErrorType>: <message>"`` when the bag failed ("" otherwise).
    elapsed_s : float
        Wall time of the bag (s).
    """

    bag: str
    result: dict[str, object] | None = None
    summary: str = ""
    error: str = ""
    elapsed_s: float = 0.0

    def as_json(self) -> dict[str, object]:
        """``{"bag": PATH, **result}`` or ``{"bag": PATH, "error": ...}``."""
        if self.result is None:
            return {"bag": self.bag, "error": self.error}
        return {"bag": self.bag, **self.result}


def _summary(res: Any) -> str:
    """``inner_race_waviness 0.95, inner_waviness_pmax (µm): 1.5 [1.49, 1.51], misfit 0.23``."""
    d = res.diagnosis
    if not d.has_verdict:
        return f"no verdict ({d.no_verdict})"
    if not d.faults:
        return "healthy"
    h = d.faults[0]
    text = f"{h.type.value} {h.confidence:.2f}"
    fit = next((o for o in res.fits if o.hypothesis is h), None)
    if fit is not None:
        text += (f", {fit.size.text()}, misfit {fit.size.misfit:.2f}" if fit.size is not None
                 else f", size not fitted: {fit.reason}")
    more = len(d.faults) - 1
    return text + (f" (+{more} more)" if more else "")


def result_of_bag(job: AnalyzeJob) -> BagResult:
    """Analyse one bag; any failure is the result's ``error`` (the batch goes on)."""
    from rotorcm.apps.cli._bagcli import quiet_bag_warnings
    from rotorcm.apps.cli.analyze import diagnose

    t0 = time.perf_counter()
    args = job.namespace()
    try:
        with quiet_bag_warnings():
            res = diagnose(args)
        return BagResult(job.bag, res.as_json(fit=bool(args.fit)), _summary(res),
                         elapsed_s=time.perf_counter() - t0)
    except Exception as exc:  # one bag's failure of any kind must not end the batch
        return BagResult(job.bag, error=f"{type(exc).__name__}: {exc}",
                         elapsed_s=time.perf_counter() - t0)


def evaluate_job(job: AnalyzeJob, carry: object) -> tuple[BagResult, None]:
    """Study-engine ``evaluate``: one bag per point."""
    return result_of_bag(job), None
