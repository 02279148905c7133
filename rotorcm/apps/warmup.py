"""Compile (or load from the disk cache) every numba kernel once: ``python -m rotorcm.apps.warmup``.

``make test`` and ``make demo`` run this first, so that a cold cache on a fresh machine
(about a minute of compilation per model on this machine kind) is paid once, outside the
per-test timeouts and the demo's live timing. A second run only loads the cache.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from typing import Any

import numpy as np

__all__ = ["main", "warm_up"]


def _sim() -> None:
    from rotor_sim_node.models import create_model

    model = create_model("ball_bearing", preset="jis6306", sample_rate_hz=5000.0)
    model.advance(200)


def _analyzer() -> None:
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from rotorcm.bearings import load_preset
    from rotorcm.signals import Quantity, VibrationBlock

    fs, n = 4000.0, 8000
    rng = np.random.default_rng(0)
    t = np.arange(n) / fs
    x = np.sin(2 * np.pi * 20 * t) + 0.1 * rng.normal(size=n)
    for q in (Quantity.DISPLACEMENT, Quantity.ACCELERATION):
        block = VibrationBlock(0, "w", q, q.si_unit, fs, 0, ("x", "y"), np.vstack([x, x[::-1]]))
        analyze(block, bearing=load_preset("jis6306"), shaft_hz=20.0,
                config=AnalyzerConfig(window_s=1.0))


def _gas() -> None:
    if importlib.util.find_spec("rotor_sim_node.gas_journal.model") is None:
        return
    from rotor_sim_node.gas_journal import model as gas

    params_cls: Any = getattr(gas, "GasJournalParams", None)
    if params_cls is None:
        from rotor_sim_node.gas_journal.params import GasJournalParams as params_cls
    m = gas.GasJournalModel(params_cls(), sample_rate_hz=None)
    m.advance(2)


STAGES = {"simulator": _sim, "analyzer": _analyzer, "gas bearing": _gas}


def warm_up(verbose: bool = True) -> dict[str, float]:
    """Run every stage; returns seconds per stage. A failing stage is reported, not fatal."""
    times: dict[str, float] = {}
    for name, fn in STAGES.items():
        t0 = time.perf_counter()
        try:
            fn()
        except Exception as exc:
            if verbose:
                print(f"[warmup] {name}: skipped ({type(exc).__name__}: {exc})")
            continue
        times[name] = time.perf_counter() - t0
    if verbose:
        print("[warmup] numba kernels ready: "
              + ", ".join(f"{k} {v:.1f} s" for k, v in times.items()))
    return times


def main() -> int:
    """Entry point of ``python -m rotorcm.apps.warmup``."""
    warm_up()
    return 0


if __name__ == "__main__":
    sys.exit(main())
