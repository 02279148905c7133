"""Machine calibration: the simulator parameters of a healthy machine, from its own record.

``rotorcm calibrate HEALTHY_BAG -o machine.toml`` starts from a preset (or the bag's own
simulator parameters) and fits, jointly (bounded least squares), the parameters that set a
healthy machine's response (docs/fault_size.md, "Calibration"):

======================================  =======================================================
``radial_gap_m``                        mean position and RMS of every channel (the static
                                        drop of the journal into its gap)
``eccentricity_m``                      1X levels (the residual unbalance)
``journal_damping_n_s_per_m``           VC harmonic and 1X levels (the resonance amplitudes)
``shaft_stiffness_n_per_m``             VC harmonic and 1X levels
======================================  =======================================================

each within ``1/RANGE … RANGE`` times its starting value. The machine file (TOML) holds the
calibrated flat simulator parameters
under ``[machine]`` and, under ``[calibration]``, each fitted value with its interval and
misfit; ``rotorcm analyze --machine machine.toml --fit`` then sizes faults of that machine.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w
from scipy.optimize import least_squares

from fault_analyzer_node.model_fit import (
    LINE_LEVEL_SIGMA_DB,
    SizeEstimate,
    floor_limited,
    line_levels_db,
)
from rotor_sim_node.ball_rotor import CHANNEL_NAMES, simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.apps.fit import (
    DISCARD_TURNS,
    FAULT_SIZE_KEYS,
    NOISE_KEYS,
    SEGMENTS,
    position_features,
    segment_samples,
)
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity, VibrationBlock

#: the calibrated parameters, in the order of a sweep, and what each is fitted to
CALIBRATED = (("radial_gap_m", "position"), ("eccentricity_m", "lines"),
              ("journal_damping_n_s_per_m", "lines"), ("shaft_stiffness_n_per_m", "lines"))
#: search range: 1/RANGE … RANGE times the starting value
RANGE = 4.0
#: VC harmonics used by the line features (q = 1 … VC_HARMONICS), with 1X
VC_HARMONICS = 4
#: format version of the machine file
MACHINE_FILE_VERSION = 1


@dataclass(frozen=True, slots=True)
class Calibration:
    """Result of :func:`calibrate_machine`.

    Attributes
    ----------
    params : SimParams
        The calibrated healthy machine (faults and noise zero).
    estimates : list of SizeEstimate
        The last sweep's fit of each calibrated parameter.
    misfit : float
        Largest misfit of the last sweep (1 = reproduced to the line-level accuracy).
    """

    params: SimParams
    estimates: list[SizeEstimate]
    misfit: float


def healthy_start(params: SimParams) -> SimParams:
    """``params`` with every fault size and the sensor noise set to zero."""
    return params.with_updates(**{k: 0.0 for k in (*FAULT_SIZE_KEYS, *NOISE_KEYS)})


def calibrate_machine(block: VibrationBlock, shaft_hz: float, start: SimParams, *,
                      progress: Callable[[str], None] | None = None) -> Calibration:
    """Fit :data:`CALIBRATED` jointly so that the simulated healthy machine matches ``block``.

    Bounded least squares (``scipy.optimize.least_squares``, trust-region reflective) in
    ``log10`` of each parameter, over the features of :data:`CALIBRATED` (mean positions in
    units of 1 µm, RMS and line levels in dB: a residual of 1 weighs as 1 dB); intervals from
    the Jacobian, ``cov = σ² (JᵀJ)⁻¹`` with σ = 1 (dB, :data:`LINE_LEVEL_SIGMA_DB`).

    Parameters
    ----------
    block : VibrationBlock
        Healthy displacement record (m), DC-coupled, channels named as the simulator's.
    shaft_hz : float
        Measured shaft speed (Hz).
    start : SimParams
        Starting machine (a preset, or the bag's simulator parameters).
    progress : callable, optional
        Called with one line per fitted parameter at the end.

    Returns
    -------
    Calibration

    Raises
    ------
    ParameterError
        Not a displacement record, or channels the simulator does not have.
    """
    if block.quantity is not Quantity.DISPLACEMENT:
        raise ParameterError("quantity", block.quantity.name.lower(), "displacement")
    rate = float(block.sample_rate_hz)
    machine = healthy_start(start).with_updates(shaft_speed_hz=float(shaft_hz))
    missing = [c for c in block.channel_names if c not in CHANNEL_NAMES]
    if missing:
        raise ParameterError("channels", missing,
                             f"channels of the simulator: {', '.join(CHANNEL_NAMES)}")
    rows = [CHANNEL_NAMES.index(c) for c in block.channel_names]
    vc = machine.bearing.frequencies(shaft_hz).vc_hz
    freqs = [f for f in (shaft_hz, *(q * vc for q in range(1, VC_HARMONICS + 1)))
             if f < 0.45 * rate]
    nperseg = segment_samples(rate, shaft_hz, block.samples.shape[1])
    _, floor_db = line_levels_db(block.samples, rate, freqs, nperseg=nperseg)

    def features(x: np.ndarray) -> np.ndarray:
        line, _ = line_levels_db(x, rate, freqs, nperseg=nperseg)
        return np.concatenate([position_features(x), floor_limited(line, floor_db)])

    measured = features(block.samples)
    duration, discard = SEGMENTS * nperseg / rate, max(0.5, DISCARD_TURNS / shaft_hz)
    keys = [k for k, _ in CALIBRATED]
    u0 = np.array([math.log10(max(float(machine.get_param(k)), 1e-6))  # type: ignore[arg-type]
                   for k in keys])
    lo, hi = u0 - math.log10(RANGE), u0 + math.log10(RANGE)
    evaluations = 0

    def residual(u: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        p = machine.with_updates(**{k: float(10.0**v) for k, v in zip(keys, u, strict=True)})
        x = chunk_to_records(simulate(p, duration, rate, discard))[0].samples[rows]
        return (features(x) - measured) / LINE_LEVEL_SIGMA_DB

    # multi-start: the level surface has local minima (a resonance can be matched by
    # damping or by stiffness); starts at the corners of the damping x stiffness range's
    # inner half and at the start itself, the best polished result kept
    res = None
    half = 0.5 * math.log10(RANGE)
    starts = [u0] + [u0 + np.array([0.0, 0.0, a, b]) for a in (-half, half)
                     for b in (-half, half)]
    for u_start in starts:
        r = least_squares(residual, np.clip(u_start, lo, hi), bounds=(lo, hi), diff_step=0.01,
                          x_scale=0.1, max_nfev=40, method="trf")
        if res is None or r.cost < res.cost:
            res = r
        if np.sqrt(np.mean(res.fun**2)) < 1.0:  # reproduced within σ: no need to go on
            break
    assert res is not None
    misfit = float(np.sqrt(np.mean(res.fun**2)))
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        sd = np.full(len(keys), np.inf)
    estimates = []
    for i, key in enumerate(keys):
        u, s = float(res.x[i]), float(sd[i])
        ulo, uhi = max(u - s, lo[i]), min(u + s, hi[i])
        estimates.append(SizeEstimate(parameter=key, value=10.0**u, low=10.0**ulo,
                                      high=10.0**uhi, unit=_unit(key), misfit=misfit,
                                      residual_db=misfit, identifiable=bool(
                                          np.isfinite(s) and ulo > lo[i] and uhi < hi[i]),
                                      evaluations=evaluations))
        if progress is not None:
            e = estimates[-1]
            progress(f"{key}: {e.value:.4g} [{e.low:.4g}, {e.high:.4g}] {e.unit}")
    fitted = machine.with_updates(**{e.parameter: e.value for e in estimates})
    return Calibration(params=fitted, estimates=estimates, misfit=misfit)


def _unit(key: str) -> str:
    for suffix, unit in (("_n_s_per_m", "N s/m"), ("_n_per_m", "N/m"), ("_m", "m")):
        if key.endswith(suffix):
            return unit
    return "-"


def write_machine_file(path: Path, cal: Calibration, *, source: str) -> None:
    """Write the machine file (TOML): ``version``, ``source``, ``[machine]`` (the flat
    simulator parameters), ``[calibration.KEY]`` ``{value, low, high, unit, misfit}``."""
    flat = {k: v for k, v in cal.params.as_flat_dict().items() if v is not None}
    doc = {"version": MACHINE_FILE_VERSION, "source": source,
           "machine": flat,
           "calibration": {e.parameter: {"value": e.value, "low": e.low, "high": e.high,
                                         "unit": e.unit, "misfit": e.misfit,
                                         "identifiable": e.identifiable}
                           for e in cal.estimates}}
    with open(path, "xb") as f:  # never replaces a file
        tomli_w.dump(doc, f)


def read_machine_file(path: str | Path) -> SimParams:
    """The healthy machine of a machine file (faults and noise zero).

    Raises
    ------
    ParameterError
        Unreadable TOML, another format version, or invalid parameters (the message names
        the key).
    """
    try:
        doc = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError("machine file", str(path), f"a readable TOML file ({exc})") \
            from None
    if doc.get("version") != MACHINE_FILE_VERSION:
        raise ParameterError("machine file version", doc.get("version"),
                             str(MACHINE_FILE_VERSION))
    machine = doc.get("machine")
    if not isinstance(machine, dict):
        raise ParameterError("machine file [machine]", type(machine).__name__,
                             "a table of simulator parameters")
    try:
        return healthy_start(SimParams.from_flat_dict(machine))
    except (TypeError, ValueError) as exc:
        raise ParameterError("machine file [machine]", str(exc), "valid parameters") from None


def fit_quality(estimates: Sequence[SizeEstimate]) -> str:
    """One line: the worst misfit and whether every parameter was identifiable."""
    worst = max(estimates, key=lambda e: e.misfit)
    loose = [e.parameter for e in estimates if not e.identifiable]
    tail = f"; not identifiable: {', '.join(loose)}" if loose else ""
    return f"misfit {worst.misfit:.2f} (worst: {worst.parameter}){tail}"


__all__ = ["CALIBRATED", "Calibration", "calibrate_machine", "fit_quality",
           "read_machine_file", "write_machine_file"]
