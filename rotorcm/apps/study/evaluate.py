"""Evaluation of one study point: simulate, take the Poincaré section, reduce to one row.

:func:`evaluate_point` is the per-point function of a study (it runs on the Dask workers):
build the parameter set (preset + fixed + the point's swept values + the point's seed),
start the model from the previous point's final state (continuation) or from static
equilibrium, discard the transient, keep ``kept_revolutions`` and reduce the kept window to
the columns of :func:`result_schema`:

- ``poincare_<coord>``: section values (docs/model.md §5: keyphasor instants, or the T_vc instants
of
  the cage for a balanced ball-bearing rotor);
- ``motion``: the analyzer's :func:`fault_analyzer_node.motion.classify_motion` on the section
  of all kept coordinates, each scaled by the RMS of its signal (period-k, quasi-periodic,
  chaotic, unknown);
- ``lines_*``: the strongest peaks of the Hann amplitude spectrum of one coordinate
  (:func:`fault_analyzer_node.peaks.find_peaks`), frequency (Hz), amplitude and order;
- ``<coord>_{mean,rms,min,max,pp}_<unit>``: amplitude statistics of the kept record;
- ``diagnosis*``: the analyzer's :func:`fault_analyzer_node.analysis.analyze_samples`
  (displacement record with keyphasor instants).

A point whose simulation fails (integrator, film rub, no equilibrium, invalid combination)
becomes a row with ``status`` ``failed`` and the message; the next point of the task then
starts from equilibrium again.
"""

from __future__ import annotations

import json
import math
import time
from typing import Any

import numpy as np
import pyarrow as pa

from rotorcm.apps.study.models import FAILURE_ERRORS, ModelAdapter, StudyModel, adapter
from rotorcm.apps.study.spec import Section, StudySpec

__all__ = ["TIMING_COLUMNS", "evaluate_point", "result_schema", "run_task"]

#: columns that hold wall-clock measurements (excluded from reproducibility comparisons)
TIMING_COLUMNS: tuple[str, ...] = ("cost_s", "cpu_s")
_TRANSIENT_BLOCK_REVS = 20


def _unit(coord: str) -> str:
    return "m_per_s" if coord.endswith("_velocity") else "m"


def _stat_columns(coord: str) -> list[str]:
    return [f"{coord}_{s}_{_unit(coord)}" for s in ("mean", "rms", "min", "max", "pp")]


def result_schema(spec: StudySpec) -> pa.Schema:
    """Arrow schema of the rows of ``spec`` (same for every point, failed or not).

    Columns: ``point_id``, ``task_id``, ``index_<k>`` per axis, one column per swept
    parameter (its SI unit), ``point_seed``, ``status``, ``message``, ``shaft_hz``, then the
    kept quantities (module docstring), ``cost_s`` (wall time of the point, s) and ``cpu_s``
    (CPU time of the point in its process, s: the load-independent per-point cost).
    Quantities a point does not have (failed point, ``motion_k01`` of a periodic motion)
    are null.
    """
    cols: list[pa.Field] = [pa.field("point_id", pa.int64()), pa.field("task_id", pa.int64())]
    cols += [pa.field(f"index_{k}", pa.int64()) for k in range(len(spec.axes))]
    cols += [pa.field(p, pa.float64()) for p in spec.parameters]
    cols += [pa.field("point_seed", pa.int64()), pa.field("status", pa.string()),
             pa.field("message", pa.string()), pa.field("shaft_hz", pa.float64()),
             pa.field("section", pa.string()), pa.field("n_section", pa.int64())]
    cols += [pa.field(f"poincare_{c}", pa.list_(pa.float64())) for c in spec.keep.poincare]
    if spec.keep.motion:
        cols += [pa.field("motion", pa.string()), pa.field("motion_period", pa.int64()),
                 pa.field("motion_k01", pa.float64())]
    if spec.keep.lines is not None:
        cols += [pa.field("lines_freq_hz", pa.list_(pa.float64())),
                 pa.field(f"lines_amplitude_{_unit(spec.keep.lines.channel)}",
                          pa.list_(pa.float64())),
                 pa.field("lines_order", pa.list_(pa.float64()))]
    for c in spec.keep.amplitude:
        cols += [pa.field(name, pa.float64()) for name in _stat_columns(c)]
    if spec.keep.diagnosis:
        cols += [pa.field("diagnosis_fault", pa.string()),
                 pa.field("diagnosis_confidence", pa.float64()),
                 pa.field("diagnosis", pa.string())]
    cols += [pa.field("cost_s", pa.float64()), pa.field("cpu_s", pa.float64())]
    return pa.schema(cols)


def _coord_index(ad: ModelAdapter, coord: str) -> int:
    n = len(ad.channels)
    if coord.endswith("_velocity"):
        return n + ad.channels.index(coord[: -len("_velocity")])
    return ad.channels.index(coord)


def _signal(chunk: Any, ad: ModelAdapter, coord: str, n: int) -> np.ndarray:
    k = _coord_index(ad, coord)
    nch = len(ad.channels)
    src = chunk.velocity if k >= nch else chunk.displacement
    return np.asarray(src[k % nch, :n], dtype=np.float64)


def _advance_revs(model: Any, revs: int, spr: int) -> None:
    done = 0
    while done < revs:
        k = min(_TRANSIENT_BLOCK_REVS, revs - done)
        model.advance(k * spr)
        done += k


def _section(spec: StudySpec, ad: ModelAdapter, params: Any, chunk: Any
             ) -> tuple[str, np.ndarray]:
    sec = spec.simulation.section
    if sec is Section.AUTO:
        use_cage = ad.model is StudyModel.BALL_BEARING and not ad.has_unbalance(params)
        sec = Section.CAGE if use_cage else Section.KEYPHASOR
    if sec is Section.CAGE:
        return sec.value, np.asarray(chunk.vc_states)
    return sec.value, np.asarray(chunk.keyphasor_states)[: spec.simulation.kept_revolutions]


def _empty_row(spec: StudySpec, schema: pa.Schema) -> dict[str, Any]:
    """Row with every kept quantity missing: null scalars, empty lists, empty message."""
    row: dict[str, Any] = {f.name: ([] if pa.types.is_list(f.type) else None) for f in schema}
    row["message"] = ""
    return row


def evaluate_point(spec: StudySpec, point_id: int, carry: np.ndarray | None = None, *,
                   task_id: int = -1) -> tuple[dict[str, Any], np.ndarray | None]:
    """Simulate and reduce one point of ``spec``.

    Parameters
    ----------
    spec : StudySpec
        The study.
    point_id : int
        Point number (first axis fastest), in [0, spec.n_points).
    carry : ndarray, optional
        Final state ``[q, q̇]`` (m, m/s) of the previous point of the same task
        (continuation); None starts from static equilibrium.
    task_id : int
        Task number stored in the row.

    Returns
    -------
    row : dict
        Values of the :func:`result_schema` columns.
    carry : ndarray or None
        Final state for the next point (None after a failure or without continuation).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    ad = adapter(spec.model)
    schema = result_schema(spec)
    row = _empty_row(spec, schema)
    values = spec.point_values(point_id)
    row.update(point_id=int(point_id), task_id=int(task_id), point_seed=spec.point_seed(point_id))
    row.update({f"index_{k}": i for k, i in enumerate(spec.axis_indices(point_id))})
    row.update(values)
    sim = spec.simulation
    try:
        base = ad.base_params(spec.preset, dict(spec.fixed))
        updates: dict[str, Any] = {k: (int(v) if ad.is_integer_key(base, k) else v)
                                   for k, v in values.items()}
        seed_key = ad.noise_seed_key()
        if seed_key and seed_key not in updates and seed_key not in dict(spec.fixed):
            updates[seed_key] = row["point_seed"]
        params = ad.with_updates(base, updates)
        row["shaft_hz"] = ad.shaft_hz(params)
        continued = carry is not None and spec.execution.continuation
        model = ad.create(params, sim.samples_per_revolution, carry if continued else None)
        spr = ad.samples_per_revolution(params, sim.samples_per_revolution)
        transient = sim.continued_transient_revolutions if continued else \
            sim.transient_revolutions
        _advance_revs(model, transient, spr)
        n_kept = sim.kept_revolutions * spr
        chunk = model.advance(n_kept + spr // 2)
        new_carry = model.state
    except FAILURE_ERRORS as exc:
        row.update(status="failed", message=f"{type(exc).__name__}: {exc}",
                   cost_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0)
        return row, None
    row["status"] = "ok"
    sec_name, states = _section(spec, ad, params, chunk)
    row["section"] = sec_name
    row["n_section"] = int(states.shape[0])
    idx = [_coord_index(ad, c) for c in spec.keep.poincare]
    for c, k in zip(spec.keep.poincare, idx, strict=True):
        row[f"poincare_{c}"] = states[:, k].tolist()
    fs = float(chunk.sample_rate_hz)
    if spec.keep.motion:
        _motion(spec, ad, params, chunk, states, idx, n_kept, row)
    if spec.keep.lines is not None:
        _lines(spec, ad, chunk, n_kept, fs, row)
    for c in spec.keep.amplitude:
        x = _signal(chunk, ad, c, n_kept)
        mean, rms, lo, hi = x.mean(), x.std(), x.min(), x.max()
        for name, v in zip(_stat_columns(c), (mean, rms, lo, hi, hi - lo), strict=True):
            row[name] = float(v)
    if spec.keep.diagnosis:
        _diagnosis(ad, params, chunk, n_kept, fs, row)
    row["cost_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0
    return row, new_carry if spec.execution.continuation else None


def _section_hz(ad: ModelAdapter, params: Any, row: dict[str, Any]) -> float:
    """Frequency of the section instants (Hz): the shaft speed, or f_vc for cage sections."""
    if row["section"] == Section.CAGE.value:
        return float(ad.bearing(params).frequencies(row["shaft_hz"]).vc_hz)
    return float(row["shaft_hz"])


def _motion(spec: StudySpec, ad: ModelAdapter, params: Any, chunk: Any, states: np.ndarray,
            idx: list[int], n_kept: int, row: dict[str, Any]) -> None:
    from fault_analyzer_node.analysis import line_power_fraction
    from fault_analyzer_node.motion import MotionKind, classify_motion
    from fault_analyzer_node.peaks import find_peaks
    from fault_analyzer_node.spectra import amplitude_spectrum

    signals = [_signal(chunk, ad, c, n_kept) for c in spec.keep.poincare]
    scales = np.array([x.std() for x in signals])
    scales = np.where(scales > 0, scales, 1.0)
    pts = states[:, idx] / scales
    try:
        # share of the power in discrete lines (as the analyzer): a short regular series
        # with all power in lines is not chaotic even when the 0–1 test's K is high
        amp = amplitude_spectrum(signals[0], float(chunk.sample_rate_hz))
        fraction = line_power_fraction(amp, 0, find_peaks(amp, min_snr=4.0).freq,
                                       harmonics_of_hz=_section_hz(ad, params, row))
        mot = classify_motion(pts, scale=math.sqrt(len(idx)), line_fraction=fraction)
    except FAILURE_ERRORS as exc:
        row["motion"] = "unknown"
        row["message"] = f"motion: {exc}"
        return
    row["motion"] = mot.label
    row["motion_period"] = int(mot.period or 0) if mot.kind is MotionKind.PERIODIC else 0
    k01 = mot.indicators.get("k01")
    row["motion_k01"] = None if k01 is None else float(k01)


def _lines(spec: StudySpec, ad: ModelAdapter, chunk: Any, n_kept: int, fs: float,
           row: dict[str, Any]) -> None:
    from fault_analyzer_node.peaks import find_peaks
    from fault_analyzer_node.spectra import amplitude_spectrum

    ls = spec.keep.lines
    assert ls is not None
    x = _signal(chunk, ad, ls.channel, n_kept)
    amp = amplitude_spectrum(x, fs)
    pk = find_peaks(amp, min_snr=4.0, max_peaks=ls.count)
    f_s = row["shaft_hz"]
    row["lines_freq_hz"] = [float(f) for f in pk.freq]
    row[f"lines_amplitude_{_unit(ls.channel)}"] = [float(a) for a in pk.amplitude]
    row["lines_order"] = [float(f / f_s) for f in pk.freq]


def _diagnosis(ad: ModelAdapter, params: Any, chunk: Any, n_kept: int, fs: float,
               row: dict[str, Any]) -> None:
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze_samples
    from rotorcm.signals import Quantity

    x = np.ascontiguousarray(chunk.displacement[:, :n_kept], dtype=np.float64)
    kp = np.asarray(chunk.keyphasor_s) - chunk.start_time_s
    duration = n_kept / fs
    try:
        diag = analyze_samples(x, fs, quantity=Quantity.DISPLACEMENT,
                               channel_names=tuple(chunk.channel_names),
                               shaft_hz=row["shaft_hz"], bearing=ad.bearing(params),
                               config=AnalyzerConfig(window_s=min(1.0, duration)),
                               keyphasor_s=kp[kp * fs < n_kept - 2] if kp.size > 1 else None)
    except FAILURE_ERRORS as exc:
        row["diagnosis_fault"] = "unknown"
        row["message"] = f"diagnosis: {exc}"
        return
    d = diag.as_dict()
    row["diagnosis"] = json.dumps(d, sort_keys=True)
    top = diag.faults[0] if diag.faults else None
    row["diagnosis_fault"] = "healthy" if top is None else str(d["faults"][0]["type"])
    row["diagnosis_confidence"] = float(top.confidence) if top is not None else 0.0


def run_task(spec: StudySpec, task_id: int) -> list[dict[str, Any]]:
    """Rows of every point of task ``task_id``, continuing from point to point (in order)."""
    rows = []
    carry = None
    for pid in spec.task_points(task_id):
        row, carry = evaluate_point(spec, pid, carry, task_id=task_id)
        rows.append(row)
    return rows
