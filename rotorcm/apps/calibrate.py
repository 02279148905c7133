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

import dataclasses
import math
import re
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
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
    POSITION_SIGMA_M,
    SEGMENTS,
    position_features,
    segment_samples,
)
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity, VibrationBlock

#: the calibrated parameters, in the order of a sweep, and what each is fitted to
CALIBRATED = (("radial_gap_m", "position"), ("eccentricity_m", "lines"),
              ("journal_damping_n_s_per_m", "lines"), ("shaft_stiffness_n_per_m", "lines"))
#: search range: 1/RANGE … RANGE times the starting value, within the parameter's own range
#: (its ParamSpec, :func:`rotor_sim_node.params.describe_params`)
RANGE = 5.0
#: VC harmonics used by the line features (q = 1 … VC_HARMONICS), with 1X
VC_HARMONICS = 4
#: format version of the machine file
MACHINE_FILE_VERSION = 1
#: a calibration whose misfit exceeds this is reported as not converged (the machine file
#: says so; docs/fault_size.md "Calibration": sizing with it is not to be trusted)
MISFIT_OK = 1.5
#: damping values of the coarse global stage (log-spaced over the bounds)
COARSE_DAMPING = 9
#: a local run ending under this misfit ends the multi-start (the record is reproduced)
MISFIT_EXACT = 0.3
#: local least-squares runs started from the best coarse points (the best result kept)
LOCAL_STARTS = 3
#: function evaluations of one local least-squares run
LOCAL_NFEV = 30


@dataclass(frozen=True, slots=True)
class Calibration:
    """Result of :func:`calibrate_machine`.

    Attributes
    ----------
    params : SimParams
        The calibrated healthy machine (faults and noise zero).
    estimates : list of SizeEstimate
        Each calibrated parameter with its 68 % interval (from the Jacobian).
    misfit : float
        RMS residual of the features in units of σ (1 = reproduced to the line-level
        accuracy, 1 dB and 1 µm).
    evaluations : int
        Simulator runs.
    channels : dict
        The channel map applied (bag name → simulator name); empty when none.
    """

    params: SimParams
    estimates: list[SizeEstimate]
    misfit: float
    evaluations: int = 0
    channels: dict[str, str] = field(default_factory=dict)

    @property
    def converged(self) -> bool:
        """The misfit is at most :data:`MISFIT_OK`."""
        return self.misfit <= MISFIT_OK

    def verdict(self) -> str:
        """One line: the misfit and whether the machine model can be trusted."""
        if self.converged:
            return f"calibrated: misfit {self.misfit:.2f} (<= {MISFIT_OK})"
        return (f"NOT CALIBRATED: misfit {self.misfit:.2f} > {MISFIT_OK}: the simulator does "
                "not reproduce this record with any gap, unbalance, damping and stiffness in "
                "range; do not size faults with this machine file (wrong preset, channel "
                "map, speed or a faulty machine?)")


def healthy_start(params: SimParams) -> SimParams:
    """``params`` with every fault size and the sensor noise set to zero."""
    return params.with_updates(**{k: 0.0 for k in (*FAULT_SIZE_KEYS, *NOISE_KEYS)})


def parameter_bounds(key: str, start: float, bearing: object = None) -> tuple[float, float]:
    """Search bounds of ``key`` (SI): ``start / RANGE … start · RANGE`` within the
    simulator's own range of the parameter (its ParamSpec, exclusive of 0)."""
    from rotor_sim_node.params import describe_params

    info = next(i for i in describe_params(bearing) if i.key == key)  # type: ignore[arg-type]
    lo, hi = start / RANGE, start * RANGE
    m = re.match(r"[\[(]\s*([-+0-9.e]+)\s*,\s*([-+0-9.e]+)\s*[\])]", info.allowed)
    if m:
        lo = max(lo, float(m.group(1)), 1e-12)
        hi = min(hi, float(m.group(2)))
    return lo, hi


def apply_channel_map(block: VibrationBlock, mapping: dict[str, str] | None, *,
                      strict: bool = True) -> VibrationBlock:
    """``block`` with its channels renamed by ``mapping`` (bag name → simulator name);
    channels not in the map keep their name. ``strict=False`` ignores sources the record
    does not have (a machine file's map applied to every record of a bag).

    Raises
    ------
    ParameterError
        A target that is no simulator channel (the message lists
        :data:`~rotor_sim_node.ball_rotor.CHANNEL_NAMES`), a source the record does not
        have, or two channels mapped to one name.
    """
    if not mapping:
        return block
    bad = sorted(v for v in mapping.values() if v not in CHANNEL_NAMES)
    if bad:
        raise ParameterError("channel map target", bad,
                             f"channels of the simulator: {', '.join(CHANNEL_NAMES)}")
    absent = sorted(k for k in mapping if k not in block.channel_names)
    if absent and strict:
        raise ParameterError("channel map source", absent,
                             f"channels of the record: {', '.join(block.channel_names)}")
    names = tuple(mapping.get(c, c) for c in block.channel_names)
    if len(set(names)) != len(names):
        raise ParameterError("channel map", dict(mapping), "one record channel per simulator "
                             f"channel (the record would have {', '.join(names)})")
    return dataclasses.replace(block, channel_names=names)


def parse_channel_map(text: str) -> dict[str, str]:
    """``"probe_x=disc_x,probe_y=disc_y"`` → ``{"probe_x": "disc_x", ...}``.

    Raises
    ------
    ParameterError
        An item without ``=`` or with an empty side, or a source given twice.
    """
    out: dict[str, str] = {}
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        src, sep, dst = (s.strip() for s in item.partition("="))
        if not sep or not src or not dst:
            raise ParameterError("--channel-map", item, "BAG_NAME=SIMULATOR_NAME, comma-"
                                 f"separated; simulator channels: {', '.join(CHANNEL_NAMES)}")
        if src in out:
            raise ParameterError("--channel-map", item, f"{src} mapped once")
        out[src] = dst
    bad = sorted(v for v in out.values() if v not in CHANNEL_NAMES)
    if bad:
        raise ParameterError("channel map target", bad,
                             f"channels of the simulator: {', '.join(CHANNEL_NAMES)}")
    return out


def _mean_y(x: np.ndarray, names: Sequence[str], prefix: str) -> float | None:
    rows = [i for i, c in enumerate(names) if c.startswith(prefix) and c.endswith("_y")]
    return float(np.mean(x[rows])) if rows else None


def static_start(block: VibrationBlock, machine: SimParams) -> dict[str, float]:
    """Physically informed start from the record's mean positions (docs/fault_size.md).

    The disc hangs under the journals by its static shaft deflection ``m_d g / (2 k1)``
    (two shaft halves in parallel), so with a disc and a journal ``_y`` channel
    ``k1 = m_d g / (2 (ȳ_journal − ȳ_disc))``. The gap is then set by the secant steps of
    :func:`calibrate_machine` on the mean ``y`` position. Returns the parameters it could
    estimate (empty without the channels).
    """
    names = block.channel_names
    disc, journal = _mean_y(block.samples, names, "disc"), _mean_y(block.samples, names,
                                                                    "journal")
    out: dict[str, float] = {}
    if disc is not None and journal is not None and journal - disc > 1e-8:
        m_d = float(machine.get_param("disc_mass_kg"))  # type: ignore[arg-type]
        g = float(machine.get_param("gravity_m_per_s2"))  # type: ignore[arg-type]
        out["shaft_stiffness_n_per_m"] = m_d * g / (2.0 * (journal - disc))
    return out


def calibrate_machine(block: VibrationBlock, shaft_hz: float, start: SimParams, *,
                      progress: Callable[[str], None] | None = None,
                      channel_map: dict[str, str] | None = None) -> Calibration:
    """Fit :data:`CALIBRATED` jointly so that the simulated healthy machine matches ``block``.

    Four stages, every parameter in ``log10`` within :func:`parameter_bounds`:

    1. *statics*: the shaft stiffness from the disc's static deflection under the journals
       (:func:`static_start`), the radial gap by two secant steps on the mean ``y``
       position (the journal's drop into its gap);
    2. *coarse global stage over damping*: :data:`COARSE_DAMPING` log-spaced journal
       dampings, each with the eccentricity rescaled so that the 1X level matches (1X is
       linear in the unbalance), scored by the full residual — the resonance amplification
       of the VC and 1X lines sets the damping, and a local search from the wrong side of a
       resonance stalls;
    3. *local* bounded least squares (``scipy.optimize.least_squares``, trust-region
       reflective) from the :data:`LOCAL_STARTS` best coarse points, the best kept;
    4. intervals from the Jacobian, ``cov = σ² (JᵀJ)⁻¹`` with σ = 1 (dB, µm), widened to
       span every local optimum whose misfit is within max(MISFIT_OK, 1.25 × best).

    Features: mean position of every channel (units of 1 µm), AC RMS and the 1X and VC
    harmonic levels (dB, read at the measured floor).

    Parameters
    ----------
    block : VibrationBlock
        Healthy displacement record (m), DC-coupled, channels named as the simulator's
        (after ``channel_map``).
    shaft_hz : float
        Measured shaft speed (Hz).
    start : SimParams
        Starting machine (a preset, or the bag's simulator parameters).
    progress : callable, optional
        Called with one line per stage and per fitted parameter.
    channel_map : dict, optional
        Bag channel name → simulator channel name (:func:`apply_channel_map`).

    Returns
    -------
    Calibration

    Raises
    ------
    ParameterError
        Not a displacement record, a bad channel map, or channels the simulator does not
        have.
    """
    if block.quantity is not Quantity.DISPLACEMENT:
        raise ParameterError("quantity", block.quantity.name.lower(), "displacement")
    block = apply_channel_map(block, channel_map)
    say = progress or (lambda _line: None)
    rate = float(block.sample_rate_hz)
    machine = healthy_start(start).with_updates(shaft_speed_hz=float(shaft_hz))
    missing = [c for c in block.channel_names if c not in CHANNEL_NAMES]
    if missing:
        raise ParameterError("channels", missing,
                             f"channels of the simulator: {', '.join(CHANNEL_NAMES)} "
                             "(map a measured machine's names with a channel map)")
    rows = [CHANNEL_NAMES.index(c) for c in block.channel_names]
    vc = machine.bearing.frequencies(shaft_hz).vc_hz
    freqs = [f for f in (shaft_hz, *(q * vc for q in range(1, VC_HARMONICS + 1)))
             if f < 0.45 * rate]
    # the turn-based segment, not the fit's capped one: a calibration runs once per machine,
    # has no time target, and its weakly identified journal damping was validated at it
    nperseg = segment_samples(rate, shaft_hz, block.samples.shape[1], max_s=math.inf)
    _, floor_db = line_levels_db(block.samples, rate, freqs, nperseg=nperseg)
    n_ch = len(rows)

    def features(x: np.ndarray) -> np.ndarray:
        line, _ = line_levels_db(x, rate, freqs, nperseg=nperseg)
        return np.concatenate([position_features(x), floor_limited(line, floor_db)])

    measured = features(block.samples)
    duration, discard = SEGMENTS * nperseg / rate, max(0.5, DISCARD_TURNS / shaft_hz)
    keys = [k for k, _ in CALIBRATED]
    bounds = [parameter_bounds(k, float(machine.get_param(k)), machine.bearing)  # type: ignore[arg-type]
              for k in keys]
    lo = np.log10([b[0] for b in bounds])
    hi = np.log10([b[1] for b in bounds])
    evaluations = 0

    def run(values: dict[str, float]) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        p = machine.with_updates(**values)
        return chunk_to_records(simulate(p, duration, rate, discard))[0].samples[rows]

    def as_values(u: np.ndarray) -> dict[str, float]:
        return {k: float(10.0**v) for k, v in zip(keys, u, strict=True)}

    def residual(u: np.ndarray) -> np.ndarray:
        return (features(run(as_values(u))) - measured) / LINE_LEVEL_SIGMA_DB

    def clip(key: str, value: float) -> float:
        i = keys.index(key)
        return float(np.clip(value, 10.0 ** lo[i], 10.0 ** hi[i]))

    # 1. statics: stiffness from the disc's sag, gap by secant steps on the mean y
    values = {k: clip(k, float(machine.get_param(k))) for k in keys}  # type: ignore[arg-type]
    for k, v in static_start(block, machine).items():
        values[k] = clip(k, v)
    y_rows = [i for i, c in enumerate(block.channel_names) if c.endswith("_y")]
    if y_rows:
        y_meas = float(np.mean(block.samples[y_rows]))
        gap = values["radial_gap_m"]
        y_prev: float | None = None
        gap_prev = gap
        for _ in range(3):
            y = float(np.mean(run(values)[y_rows]))
            if abs(y - y_meas) < 0.2 * POSITION_SIGMA_M:
                break
            slope = -1.0
            if y_prev is not None and gap != gap_prev:
                slope = (y - y_prev) / (gap - gap_prev)
            slope = slope if slope < -0.2 else -1.0  # mean y falls with the gap (about 1:1)
            gap_prev, y_prev = gap, y
            gap = clip("radial_gap_m", gap + (y_meas - y) / slope)
            values["radial_gap_m"] = gap
    say("statics: " + ", ".join(f"{k} {values[k]:.4g}" for k in
                                ("radial_gap_m", "shaft_stiffness_n_per_m")))

    # 2. coarse global stage over damping, the unbalance rescaled to the 1X level
    def level_1x(feat: np.ndarray) -> np.ndarray:  # the 1X level of every channel (dB)
        return feat[2 * n_ch:].reshape(n_ch, len(freqs))[:, 0]

    scored: list[tuple[float, np.ndarray]] = []
    id_d = keys.index("journal_damping_n_s_per_m")
    for d in np.logspace(lo[id_d], hi[id_d], COARSE_DAMPING):
        trial = dict(values, journal_damping_n_s_per_m=float(d))
        for _ in range(2):  # 1X is about linear in the unbalance: two rescaling steps
            gain_db = float(np.mean(level_1x(measured) - level_1x(features(run(trial)))))
            trial["eccentricity_m"] = clip("eccentricity_m",
                                           trial["eccentricity_m"] * 10.0 ** (gain_db / 20.0))
            if abs(gain_db) < 0.3:
                break
        uc = np.log10([trial[k] for k in keys])
        scored.append((float(np.sqrt(np.mean(residual(uc) ** 2))), uc))
    scored.sort(key=lambda s: s[0])
    say(f"coarse stage: best misfit {scored[0][0]:.2f} at journal damping "
        f"{10 ** scored[0][1][id_d]:.4g} N s/m")

    # 3. local least squares from the best coarse points
    res = None
    optima: list[tuple[float, np.ndarray]] = []  # (misfit, u) of every local run
    for m0, u0 in scored[:LOCAL_STARTS]:
        if res is not None and m0 > 3.0 * np.sqrt(np.mean(res.fun**2)) + 3.0:
            break  # a start that far behind does not win
        r = least_squares(residual, np.clip(u0, lo, hi), bounds=(lo, hi), diff_step=0.01,
                          x_scale=0.1, max_nfev=LOCAL_NFEV, method="trf")
        optima.append((float(np.sqrt(np.mean(r.fun**2))), r.x))
        if res is None or r.cost < res.cost:
            res = r
        if np.sqrt(np.mean(res.fun**2)) < MISFIT_EXACT:  # reproduced: no need to go on
            break
    assert res is not None
    misfit = float(np.sqrt(np.mean(res.fun**2)))

    # 4. intervals: the Jacobian's, widened to every local optimum that fits about as well
    #    (a resonance matched by damping or by stiffness leaves two near-equal minima)
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac)
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        sd = np.full(len(keys), np.inf)
    # (the coarse points count too: their misfit bounds the profile's from above)
    rivals = [u for m, u in (*optima, *scored) if m <= max(MISFIT_OK, 1.25 * misfit)]
    estimates = []
    for i, key in enumerate(keys):
        u, s = float(res.x[i]), float(sd[i])
        ulo = max(min(u - s, *(float(v[i]) for v in rivals)), float(lo[i]))
        uhi = min(max(u + s, *(float(v[i]) for v in rivals)), float(hi[i]))
        estimates.append(SizeEstimate(parameter=key, value=10.0**u, low=10.0**ulo,
                                      high=10.0**uhi, unit=_unit(key), misfit=misfit,
                                      residual_db=misfit, identifiable=bool(
                                          np.isfinite(s) and ulo > lo[i] and uhi < hi[i]),
                                      evaluations=evaluations))
        e = estimates[-1]
        say(f"{key}: {e.value:.4g} [{e.low:.4g}, {e.high:.4g}] {e.unit}")
    fitted = machine.with_updates(**{e.parameter: e.value for e in estimates})
    return Calibration(params=fitted, estimates=estimates, misfit=misfit,
                       evaluations=evaluations, channels=dict(channel_map or {}))


def _unit(key: str) -> str:
    for suffix, unit in (("_n_s_per_m", "N s/m"), ("_n_per_m", "N/m"), ("_m", "m")):
        if key.endswith(suffix):
            return unit
    return "-"


def write_machine_file(path: Path, cal: Calibration, *, source: str) -> None:
    """Write the machine file (TOML): ``version``, ``source``, ``calibration_misfit``,
    ``calibration_converged`` and ``calibration_verdict`` (:meth:`Calibration.verdict`),
    ``[machine]`` (the flat simulator parameters), ``[channels]`` (the channel map, bag name
    = simulator name, when one was used), ``[calibration.KEY]``
    ``{value, low, high, unit, misfit, identifiable}``. Never replaces a file."""
    flat = {k: v for k, v in cal.params.as_flat_dict().items() if v is not None}
    doc: dict[str, object] = {
        "version": MACHINE_FILE_VERSION, "source": source,
        "calibration_misfit": round(float(cal.misfit), 4),
        "calibration_converged": cal.converged, "calibration_verdict": cal.verdict(),
        "machine": flat}
    if cal.channels:
        doc["channels"] = dict(cal.channels)
    doc["calibration"] = {e.parameter: {"value": e.value, "low": e.low, "high": e.high,
                                        "unit": e.unit, "misfit": e.misfit,
                                        "identifiable": e.identifiable}
                          for e in cal.estimates}
    with open(path, "xb") as f:  # never replaces a file
        tomli_w.dump(doc, f)


def _read_doc(path: str | Path) -> dict[str, object]:
    try:
        doc = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError("machine file", str(path), f"a readable TOML file ({exc})") \
            from None
    if doc.get("version") != MACHINE_FILE_VERSION:
        raise ParameterError("machine file version", doc.get("version"),
                             str(MACHINE_FILE_VERSION))
    return doc


def read_machine_file(path: str | Path) -> SimParams:
    """The healthy machine of a machine file (faults and noise zero).

    Raises
    ------
    ParameterError
        Unreadable TOML, another format version, invalid parameters (the message names
        the key) or an invalid ``[channels]`` table.
    """
    doc = _read_doc(path)
    read_machine_channels(path)  # a bad [channels] table is an error of the file
    machine = doc.get("machine")
    if not isinstance(machine, dict):
        raise ParameterError("machine file [machine]", type(machine).__name__,
                             "a table of simulator parameters")
    try:
        return healthy_start(SimParams.from_flat_dict(machine))
    except (TypeError, ValueError) as exc:
        raise ParameterError("machine file [machine]", str(exc), "valid parameters") from None


def read_machine_channels(path: str | Path) -> dict[str, str]:
    """The ``[channels]`` table of a machine file (bag name → simulator name; empty when
    the file has none).

    Raises
    ------
    ParameterError
        Not a table of strings, or a target that is no simulator channel (the message lists
        :data:`~rotor_sim_node.ball_rotor.CHANNEL_NAMES`).
    """
    table = _read_doc(path).get("channels", {})
    if not isinstance(table, dict) or not all(isinstance(v, str) for v in table.values()):
        raise ParameterError("machine file [channels]", table,
                             "a table BAG_NAME = \"SIMULATOR_NAME\"")
    bad = sorted(v for v in table.values() if v not in CHANNEL_NAMES)
    if bad:
        raise ParameterError("machine file [channels] target", bad,
                             f"channels of the simulator: {', '.join(CHANNEL_NAMES)}")
    return {str(k): str(v) for k, v in table.items()}


def machine_file_verdict(path: str | Path) -> tuple[bool, str]:
    """``(converged, verdict)`` of a machine file (``True, ""`` for a file written before
    the calibration recorded them, or by hand)."""
    doc = _read_doc(path)
    return bool(doc.get("calibration_converged", True)), str(doc.get("calibration_verdict", ""))


def fit_quality(estimates: Sequence[SizeEstimate]) -> str:
    """One line: the worst misfit and whether every parameter was identifiable."""
    worst = max(estimates, key=lambda e: e.misfit)
    loose = [e.parameter for e in estimates if not e.identifiable]
    tail = f"; not identifiable: {', '.join(loose)}" if loose else ""
    return f"misfit {worst.misfit:.2f} (worst: {worst.parameter}){tail}"


__all__ = ["CALIBRATED", "MISFIT_OK", "Calibration", "apply_channel_map", "calibrate_machine",
           "fit_quality", "machine_file_verdict", "parameter_bounds", "parse_channel_map",
           "read_machine_channels", "read_machine_file", "static_start", "write_machine_file"]
