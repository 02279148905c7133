"""Compile (or load from the disk cache) every numba kernel once: ``python -m rotorcm.apps.warmup``.

The one kernel warm-up of the project. ``make test`` and ``make demo`` run :func:`warm_up`
first, so that a cold cache on a fresh machine (about a minute of compilation per model on
this machine kind) is paid once, outside the per-test timeouts and the demo's live timing. A
second run only loads the cache. A study's Dask workers run :func:`warm_up_model` (the
model the study sweeps and the motion pipeline), so the first point of a worker does not
pay the compilation.
"""

from __future__ import annotations

import importlib.util
import math
import sys
import time
from typing import Any

import numpy as np

__all__ = ["main", "warm_up", "warm_up_model"]


def _sim() -> None:
    from rotor_sim_node.models import create_model

    model = create_model("ball_bearing", preset="jis6306", sample_rate_hz=5000.0)
    model.advance(200)


def _study_model(model: Any) -> None:
    """A few revolutions of ``model`` at 16 samples per turn, as a study point runs it."""
    from rotor_sim_node.models import ModelKind, model_info
    from rotorcm.apps.study.models import FAILURE_ERRORS

    info = model_info(model)
    if info.kind is ModelKind.BALL_BEARING:
        params = info.base_params("jis6306" if "jis6306" in info.presets else info.presets[0],
                                  {})
    else:
        params = info.base_params("default", {"n_theta": 24, "n_eta": 4,
                                              "steps_per_revolution": 40})
    try:
        m = info.create(params, 16)
        m.advance(16 * 3)
    except FAILURE_ERRORS:  # pragma: no cover - warm-up must never stop a worker
        pass


def _motion() -> None:
    """The motion pipeline (spectrum, peaks, line fraction, motion) on a short series."""
    from fault_analyzer_node.motion import section_motion
    from fault_analyzer_node.spectra import amplitude_spectrum

    phase = np.arange(64) * math.sqrt(2.0)
    section_motion(np.column_stack([np.cos(phase), np.sin(phase)]),
                   amplitude_spectrum(np.sin(phase), 64.0))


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


def warm_up_model(model: Any) -> float:
    """Warm up what one study point of ``model`` runs; returns seconds.

    ``model`` is a :class:`rotor_sim_node.models.ModelKind` or its name. Runs a few
    revolutions of the model (a failing run is ignored: warm-up must never stop a worker)
    and the motion pipeline. Called once per Dask worker (plugin) and once in the client
    before a local cluster starts (so the workers load the cache).

    Raises
    ------
    ParameterError
        Unknown model name.
    """
    import fault_analyzer_node.analysis  # noqa: F401 - import cost paid here, not per point

    t0 = time.perf_counter()
    _study_model(model)
    _motion()
    return time.perf_counter() - t0


def main() -> int:
    """Entry point of ``python -m rotorcm.apps.warmup``."""
    warm_up()
    return 0


if __name__ == "__main__":
    sys.exit(main())
