"""Bifurcation sweeps of the ball-bearing rotor (docs/model.md §5 "Bifurcation diagram").

For each value of one parameter (speed, clearance, eccentricity, P0, Pmax, k3, ... — any flat
key of :class:`rotor_sim_node.params.SimParams`) the model continues from the attractor of
the previous value, discards a transient and records Poincaré samples of the disc at exact
section instants (dense output): once per revolution (keyphasor, ``T_s``) or once per ball
passage (``T_vc``).

Parallelism vs continuation: continuation is sequential by nature. The value range is split
into ``segments`` contiguous runs (default: one per worker); each starts from the static
equilibrium at its first value and continues along its own values, so hysteresis branches
can jump at segment borders (``segments=1`` gives a strictly continued diagram). With
``workers > 1`` or a ``scheduler`` the segments run as tasks of the study engine
(:func:`rotorcm.apps.study.run_points`, Dask); the numbers depend on the segments, never on the
workers.
"""

from __future__ import annotations

import enum
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.params import SimParams, param_keys
from rotorcm.errors import ParameterError
from rotorcm.validation import check_int, check_range

__all__ = ["SectionKind", "SweepResult", "auto_section", "run_sweep", "save_sweep"]

_TWO_PI = 2.0 * math.pi
#: sample rate of the (discarded) sensor output during sweeps; sections use dense output
_SWEEP_FS = 1000.0


class SectionKind(enum.Enum):
    """Poincaré section of a sweep (docs/model.md §5)."""

    #: once per shaft revolution (keyphasor instants); right with unbalance or inner waviness
    SHAFT = "shaft"
    #: once per VC period T_vc; right for a balanced rotor with healthy / outer-wavy bearings
    VC = "vc"
    #: SHAFT if the forcing holds the shaft frequency (unbalance, inner faults), else VC
    AUTO = "auto"


def auto_section(params: SimParams) -> SectionKind:
    """Section period of docs/model.md §5 for these parameters (SHAFT or VC)."""
    f = params.faults
    shaft_forced = (params.unbalance.eccentricity_m > 0.0 or f.inner_waviness_pmax_m > 0.0
                    or f.inner_spall_depth_m > 0.0 or f.ball_waviness_pmax_m > 0.0
                    or f.ball_spall_depth_m > 0.0)
    return SectionKind.SHAFT if shaft_forced else SectionKind.VC


@dataclass(frozen=True)
class SweepResult:
    """Bifurcation data.

    Attributes
    ----------
    param : str
        Swept flat key.
    values : ndarray, shape (m,)
        Parameter values (SI unit of the key).
    x_m, y_m, vx_m_per_s : ndarray, shape (m, n_points)
        Disc x, y (m) and ẋ (m/s) at the section instants (NaN if fewer instants, e.g. at 0
        speed).
    section : SectionKind
        Section used.
    segments : list of (int, int)
        Index ranges computed by one continued run each.
    elapsed_s : float
        Wall time (s).
    params_json : str
        Base parameter set (JSON).
    """

    param: str
    values: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    vx_m_per_s: np.ndarray
    section: SectionKind
    segments: list[tuple[int, int]] = field(default_factory=list)
    elapsed_s: float = 0.0
    params_json: str = ""


def _collect(rotor: BallBearingRotor, section: SectionKind, n_points: int) -> np.ndarray:
    """Advance until ``n_points`` section states are collected; returns (n_points, 12)."""
    prm = rotor.params
    fs_shaft = prm.speed.shaft_speed_hz
    out = np.full((n_points, 12), np.nan)
    if fs_shaft <= 0.0:
        return out
    period = 1.0 / fs_shaft
    if section is SectionKind.VC:
        period /= prm.bearing.n_balls * prm.bearing.cage_ratio
    got = 0
    while got < n_points:
        need = n_points - got
        chunk = rotor.advance(max(1, math.ceil((need + 1) * period * _SWEEP_FS)))
        states = chunk.keyphasor_states if section is SectionKind.SHAFT else chunk.vc_states
        take = min(need, states.shape[0])
        out[got:got + take] = states[:take]
        got += take
    return out


def _value_states(rotor: BallBearingRotor, section: SectionKind, n_points: int,
                  discard_revolutions: float, min_discard_s: float) -> np.ndarray:
    """Discard the transient at the rotor's current value, then collect the section states."""
    fs_shaft = rotor.params.speed.shaft_speed_hz
    discard = max(min_discard_s, discard_revolutions / fs_shaft if fs_shaft > 0 else 0.0)
    rotor.advance(max(1, round(discard * _SWEEP_FS)))
    return _collect(rotor, section, n_points)


def _engine_point(point: dict, carry: BallBearingRotor | None
                  ) -> tuple[np.ndarray, BallBearingRotor]:
    """Study-engine evaluation of one value; ``carry`` is the rotor of the previous value."""
    if carry is None:
        base = SimParams.from_flat_dict(json.loads(point["base_json"]))
        carry = BallBearingRotor(base.set_param(point["param"], point["value"]),
                                 sample_rate_hz=_SWEEP_FS)
    else:
        carry.update(**{point["param"]: point["value"]})
    states = _value_states(carry, SectionKind(point["section"]), point["n_points"],
                           point["discard_revolutions"], point["min_discard_s"])
    return states, carry


def _bar(done: int, total: int, t0: float, stream=sys.stderr) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    rate = done / max(time.perf_counter() - t0, 1e-9) * 60.0
    stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} values "
                 f"({rate:.1f}/min)")
    if done >= total:
        stream.write("\n")
    stream.flush()


def run_sweep(base: SimParams, param: str, values: Sequence[float] | np.ndarray, *,
              n_points: int = 100, discard_revolutions: float = 200.0,
              min_discard_s: float = 1.0,
              section: SectionKind = SectionKind.AUTO, workers: int = 1,
              segments: int | None = None, scheduler: str | None = None,
              progress: Callable[[int, int], None] | None = None) -> SweepResult:
    """Bifurcation data: continued runs over ``values`` of flat key ``param``.

    Parameters
    ----------
    base : SimParams
        Parameters of everything not swept.
    param : str
        Flat key to sweep (e.g. ``shaft_speed_hz``, ``radial_gap_m``).
    values : sequence of float
        Values in sweep order (SI unit of the key).
    n_points : int
        Poincaré samples per value (≥ 1; docs/model.md §5 asks ≥ 100).
    discard_revolutions, min_discard_s : float
        Transient discarded per value: max(discard_revolutions·T_s, min_discard_s) (docs/model.md
        §5).
    section : SectionKind
        Section period; AUTO: SHAFT if :func:`auto_section` gives SHAFT for any value, else VC.
    workers : int
        Worker processes of the embedded Dask cluster (1 = in this process).
    segments : int, optional
        Contiguous continued segments the range is split into (default: ``workers``). The
        numbers depend on the segments only, not on where they run.
    scheduler : str, optional
        Address of an existing Dask scheduler to run the segments on.
    progress : callable, optional
        ``progress(done, total)`` after each value.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        Unknown key, empty or invalid values (each value is validated before running).
    SimulationError
        The integrator failed.
    """
    if param not in param_keys():
        raise ParameterError(param, "<unknown key>", "one of the keys " + ", ".join(param_keys()))
    vals = [float(v) for v in values]
    if not vals:
        raise ParameterError("values", values, "at least one value")
    for v in vals:
        base.set_param(param, v)  # validate every value up front
    n_points = check_int("n_points", n_points, 1, 10**6)
    check_range("discard_revolutions", discard_revolutions, 0.0, 1e7)
    check_range("min_discard_s", min_discard_s, 0.0, 1e6)
    workers = check_int("workers", workers, 1, 256)
    section = SectionKind(section)
    if section is SectionKind.AUTO:  # one section for the whole diagram
        kinds = {auto_section(base.set_param(param, v)) for v in vals}
        section = SectionKind.SHAFT if SectionKind.SHAFT in kinds else SectionKind.VC
    n_seg = min(check_int("segments", segments or workers, 1, 100_000), len(vals))
    size = math.ceil(len(vals) / n_seg)  # the study engine groups points in runs of `size`
    segs = [(a, min(a + size, len(vals))) for a in range(0, len(vals), size)]
    t0 = time.perf_counter()
    base_json = base.to_json()
    total = len(vals)
    points = [{"base_json": base_json, "param": param, "value": v, "section": section.value,
               "n_points": n_points, "discard_revolutions": discard_revolutions,
               "min_discard_s": min_discard_s} for v in vals]
    if workers == 1 and scheduler is None:  # in this process, segment after segment
        states = []
        for a, b in segs:
            carry = None  # each segment starts from the static equilibrium at its first value
            for point in points[a:b]:
                st_i, carry = _engine_point(point, carry)
                states.append(st_i)
                if progress:
                    progress(len(states), total)
    else:  # on the study engine (Dask): one task per segment, continued inside the task
        from rotorcm.apps.study import ExecutorOptions, run_points

        states = run_points(points, _engine_point, points_per_group=size,
                            options=ExecutorOptions(workers=workers, scheduler=scheduler),
                            progress=progress is not None)
    st = np.stack(states)
    return SweepResult(param=param, values=np.array(vals), x_m=st[:, :, 0], y_m=st[:, :, 1],
                       vx_m_per_s=st[:, :, 6], section=section, segments=segs,
                       elapsed_s=time.perf_counter() - t0, params_json=base_json)


def save_sweep(result: SweepResult, out: str | Path, *, plot: str | Path | None = None
               ) -> list[Path]:
    """Write ``<out>.npz`` and ``<out>.csv`` (value, index, x_d, y_d, ẋ_d) and optional PNG.

    Returns
    -------
    list of Path
        Files written.
    """
    out = Path(out)
    stem = out.with_suffix("") if out.suffix in (".npz", ".csv") else out
    npz, csv = stem.with_suffix(".npz"), stem.with_suffix(".csv")
    np.savez(npz, param=result.param, values=result.values, x_m=result.x_m, y_m=result.y_m,
             vx_m_per_s=result.vx_m_per_s, section=result.section.value,
             segments=np.array(result.segments), params_json=result.params_json)
    m, n = result.x_m.shape
    table = np.column_stack([np.repeat(result.values, n), np.tile(np.arange(n), m),
                             result.x_m.ravel(), result.y_m.ravel(), result.vx_m_per_s.ravel()])
    np.savetxt(csv, table, delimiter=",", fmt=["%.10g", "%d", "%.10e", "%.10e", "%.10e"],
               header=f"{result.param},point,disc_x_m,disc_y_m,disc_vx_m_per_s", comments="")
    written = [npz, csv]
    if plot is not None:  # the one bifurcation plot of the suite (rotorcm.apps.report)
        from rotorcm.apps.report.bifurcation import plot_bifurcation

        plot_bifurcation(npz, plot,
                         title=f"bifurcation diagram: disc x at the {result.section.value} "
                               f"section vs {result.param}")
        written.append(Path(plot))
    return written
