"""Randomized diagnosis-accuracy benchmark: simulated machines drawn over the whole envelope.

Each :class:`Scenario` is one machine (bearing geometry, nominal radial gap γ0, shaft speed,
residual unbalance), one condition (healthy, one fault, or unbalance plus one bearing fault)
of a size drawn log-uniformly over a decade or more, a sensor set (displacement; +velocity;
+acceleration), sensor noise, and whether the analyzer gets a healthy baseline and journal
probes. :func:`run_scenario` simulates the machine twice, with the condition and healthy
(the *twin*: same machine, same start, the residual unbalance only), analyses the faulty run
as ``rotorcm analyze`` would (all quantities of the sensor set fused) and scores the call.

The healthy twin is both the baseline (when the scenario grants one) and the oracle of
identifiability: a condition whose response equals the twin's to within
:data:`NO_EFFECT_REL` has no effect on any sensor (odd ball-waviness orders cancel in the
two-point contact; an outer-race spall outside the loaded arc is never touched), so no
method can diagnose it and declining is right. Outer-race waviness without a baseline is
the second such class: it adds no line of its own, only changes VC amplitudes (docs/model.md,
line sets). The third, for every fault type alike, is detectability against the sensor
noise: a fault whose strongest changed line (noise-free faulty minus reference, the
analyzer's Welch settings, the whole band) stays below the median of the drawn noise's
spectrum (:data:`BELOW_NOISE_DB`, 0 dB) changes nothing the sensors can resolve; declining is
right and a call of the injected fault is right too (:func:`strongest_change_db`). All are
counted apart. In a two-fault run the bearing fault is judged against the unbalance-only
twin: one with no effect beside the unbalance, or below the noise, is not required
(``hidden``, with its reason), and the run is scored on the unbalance.

No rule, threshold or weight of the analyzer is fitted here: this module only measures.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter, defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "GEOMETRIES",
    "Outcome",
    "Scenario",
    "cage_start_angle_rad",
    "calibrated_outcome",
    "draw_scenarios",
    "location",
    "outcome_from_record",
    "outcome_record",
    "run_scenario",
    "scenario_context",
    "scenario_params",
    "summarize",
]

#: relative RMS difference between a faulty run and its healthy twin below which the
#: condition has no effect on the sensors (the integrator tolerance is 1e-8; an identical
#: right-hand side gives an identical response)
NO_EFFECT_REL = 1e-6
#: detectability against the sensor noise: a fault whose strongest changed line (the
#: noise-free faulty-minus-reference spectrum, the analyzer's Welch settings, 0 Hz to Nyquist,
#: every channel of every quantity of the sensor set) stays below the median amplitude of the
#: drawn sensor noise's spectrum by this margin (dB) changes no line by more than the noise
#: (see :func:`strongest_change_db`)
BELOW_NOISE_DB = 0.0
#: reason of the declinable class "below the sensor noise"
BELOW_NOISE = "no line changed by more than the sensor noise (strongest change below the floor)"
#: status confidence from which the node shows WARN (rotorcm.health.HealthPolicy default):
#: a healthy run with a hypothesis at or above it is a false alarm
WARN_CONFIDENCE = 0.3
#: "confidently wrong": top hypothesis at or above this confidence and the wrong location
CONFIDENT = 0.7

#: bearing geometries of the draws: preset name and bearing-key overrides. ``6305`` is a
#: third geometry (7 balls of 10.32 mm on a 44.5 mm pitch circle, [A] catalogue-typical
#: values; Hertz constant scaled from the 6306 with √(d)) on the JIS 6306 rotor.
GEOMETRIES: dict[str, tuple[str, dict[str, float]]] = {
    "jis6306": ("jis6306", {}),
    "skf6205": ("skf6205", {}),
    "6305": ("jis6306", {"n_balls": 7, "inner_race_contact_diameter_m": 0.03418,
                         "outer_race_contact_diameter_m": 0.05482,
                         "hertz_constant_n_per_m1_5": 1.2e10}),
}

#: fault kinds and their truth types (analyzer FaultType values)
_SINGLE = ("unbalance", "excessive_clearance", "inner_race_waviness", "outer_race_waviness",
           "ball_waviness", "inner_race_defect", "outer_race_defect", "ball_defect")
_BEARING = _SINGLE[2:]
_SENSORS = ("d", "dv", "dva")


def location(fault_type: str) -> str:
    """Component a fault type points to: ``inner``, ``outer``, ``ball``, ``rotor``,
    ``clearance`` or ``none``."""
    for loc in ("inner", "outer", "ball"):
        if fault_type.startswith(loc):
            return loc
    return {"unbalance": "rotor", "excessive_clearance": "clearance"}.get(fault_type, "none")


@dataclass(frozen=True)
class Scenario:
    """One drawn case (SI units).

    Attributes
    ----------
    index : int
        Position in the draw.
    geometry : str
        Key of :data:`GEOMETRIES`.
    speed_hz : float
        Shaft speed (Hz).
    gap_m : float
        Nominal radial gap γ0 (m) of the machine (the analyzer's nominal value).
    residual_m : float
        Residual mass eccentricity of the healthy machine (m).
    faults : tuple of str
        Injected fault types (empty = healthy).
    overrides : dict
        Simulator keys of the injected faults.
    size_u : float
        Position of the primary fault's size in its drawn range, 0 (barely visible) … 1
        (severe), on the log scale; 1 for healthy runs.
    sensors : str
        ``d``, ``dv`` or ``dva`` (displacement, + velocity, + acceleration).
    baseline : bool
        The analyzer gets the healthy twin as baseline.
    journal : bool
        The analyzer gets the journal probes (DC-coupled, from the housing centre).
    noise_frac : float
        Gaussian sensor noise, fraction of each channel's RMS.
    seed : int
        Seed of the sensor noise.
    """

    index: int
    geometry: str
    speed_hz: float
    gap_m: float
    residual_m: float
    faults: tuple[str, ...]
    overrides: dict[str, Any]
    size_u: float
    sensors: str
    baseline: bool
    journal: bool
    noise_frac: float
    seed: int

    @property
    def label(self) -> str:
        """Truth label: ``healthy``, a fault type, or ``<bearing fault>+unbalance``."""
        if not self.faults:
            return "healthy"
        return "+".join(self.faults)

    @property
    def primary(self) -> str:
        """The fault whose size is ``size_u`` (the bearing fault of a two-fault run)."""
        return self.faults[-1] if self.faults else "healthy"

    def describe(self) -> str:
        """One line for the failure list."""
        keys = ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                         for k, v in self.overrides.items())
        return (f"#{self.index} {self.label} on {self.geometry} at {60 * self.speed_hz:.0f} rpm,"
                f" γ0 {self.gap_m * 1e6:.1f} µm, e0 {self.residual_m * 1e6:.1f} µm, "
                f"sensors {self.sensors}{' +baseline' if self.baseline else ''}"
                f"{' +journal' if self.journal else ''}, noise {100 * self.noise_frac:.1f} %; "
                f"{keys}")


def _n_balls(geometry: str) -> int:
    """Ball count of a :data:`GEOMETRIES` entry (the preset's unless overridden)."""
    from rotorcm.bearings import load_preset

    preset, bearing = GEOMETRIES[geometry]
    return int(bearing.get("n_balls", load_preset(preset).n_balls))


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> tuple[float, float]:
    u = float(rng.uniform())
    return lo * (hi / lo) ** u, u


def _race_order(rng: np.random.Generator, n_balls: int) -> int:
    """Race waviness order in 2…40; half the draws at q·Nb or q·Nb ± 1 (the orders the
    line sets single out), the rest uniform."""
    if rng.uniform() < 0.5:
        q = int(rng.integers(1, 40 // n_balls + 1))
        return int(np.clip(q * n_balls + int(rng.integers(-1, 2)), 2, 40))
    return int(rng.integers(2, 41))


def _fault(rng: np.random.Generator, kind: str, gap_m: float, n_balls: int
           ) -> tuple[dict[str, Any], float]:
    """Simulator overrides and size position of one fault."""
    if kind == "unbalance":
        e, u = _log_uniform(rng, 10e-6, 200e-6)
        return {"eccentricity_m": e}, u
    if kind == "excessive_clearance":
        k, u = _log_uniform(rng, 1.5, 4.0)
        return {"radial_gap_m": k * gap_m}, u
    if kind.endswith("waviness"):
        race = kind.split("_")[0]
        pmax, u = _log_uniform(rng, 0.2e-6, 5e-6)
        order = int(rng.integers(2, 11)) if race == "ball" else _race_order(rng, n_balls)
        return {f"{race}_waviness_pmax_m": pmax, f"{race}_waviness_order": order,
                f"{race}_waviness_phase_rad": float(rng.uniform(-math.pi, math.pi))}, u
    part = kind.split("_")[0]
    depth, u = _log_uniform(rng, 2e-6, 30e-6)
    return {f"{part}_spall_depth_m": depth,
            f"{part}_spall_width_rad": float(_log_uniform(rng, 0.02, 0.2)[0]),
            f"{part}_spall_angle_rad": float(rng.uniform(-math.pi, math.pi))}, u


def draw_scenarios(seed: int, n: int) -> list[Scenario]:
    """``n`` scenarios from ``np.random.default_rng(seed)``.

    Machine: geometry uniform over :data:`GEOMETRIES`; 600–6000 rpm and γ0 5–25 µm
    log-uniform; residual unbalance 0–10 µm. Condition: healthy 15 %, each single fault
    9 %, unbalance plus one bearing fault 13 %. Sensors, baseline and journal probes
    uniform; noise 0–5 % of RMS.
    """
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        geometry = list(GEOMETRIES)[int(rng.integers(len(GEOMETRIES)))]
        n_balls = _n_balls(geometry)
        speed_hz = _log_uniform(rng, 10.0, 100.0)[0]
        gap_m = _log_uniform(rng, 5e-6, 25e-6)[0]
        residual = float(rng.uniform(0.0, 10e-6))
        r = rng.uniform()
        if r < 0.15:
            faults: tuple[str, ...] = ()
        elif r < 0.87:
            faults = (_SINGLE[min(int((r - 0.15) / 0.09), len(_SINGLE) - 1)],)
        else:
            faults = ("unbalance", _BEARING[int(rng.integers(len(_BEARING)))])
        overrides: dict[str, Any] = {}
        size_u = 1.0
        for f in faults:
            o, size_u = _fault(rng, f, gap_m, n_balls)
            overrides.update(o)
        out.append(Scenario(
            index=i, geometry=geometry, speed_hz=speed_hz, gap_m=gap_m, residual_m=residual,
            faults=faults, overrides=overrides, size_u=size_u,
            sensors=_SENSORS[int(rng.integers(3))], baseline=bool(rng.uniform() < 0.5),
            journal=bool(rng.uniform() < 0.5), noise_frac=float(rng.uniform(0.0, 0.05)),
            seed=int(rng.integers(2**31 - 1))))
    return out


@dataclass
class Outcome:
    """Scored result of one scenario.

    Attributes
    ----------
    scenario : Scenario
    calls : list of (type, confidence)
        Reported hypotheses, most likely first (empty = healthy).
    declinable : str
        Why no method can diagnose the scenario from its sensors ("" when one can).
    type_right, location_right : bool
        Scores (see :func:`score`).
    motion : str
        Motion type of the analyzer's window.
    wall_s : float
        Simulation and analysis wall time (s).
    error : str
        Exception text when the scenario failed to run ("" otherwise).
    hidden : tuple of str
        Faults of a two-fault run that no method can see from its sensors (outer-race
        waviness without a baseline): not required by :func:`score`.
    extra : object
        What ``run_scenario(on_diagnosis=...)`` returned (None without it).
    hidden_reason : str
        Why the faults in ``hidden`` cannot be seen ("" when none is hidden).
    change_db : float
        Strongest changed line of the (primary) fault over the sensor noise floor (dB;
        :func:`strongest_change_db`); NaN when not measured (healthy, failed).
    scores : list of float
        The rule scores of ``calls`` (same order; the input of the confidence calibration).
    confidence_basis : str
        What the confidences of ``calls`` are (``Diagnosis.confidence_basis``).
    """

    scenario: Scenario
    calls: list[tuple[str, float]] = field(default_factory=list)
    declinable: str = ""
    type_right: bool = False
    location_right: bool = False
    motion: str = ""
    wall_s: float = 0.0
    error: str = ""
    hidden: tuple[str, ...] = ()
    extra: Any = None
    hidden_reason: str = ""
    change_db: float = math.nan
    scores: list[float] = field(default_factory=list)
    confidence_basis: str = ""

    @property
    def top(self) -> tuple[str, float]:
        """Top call (``healthy``, 1 − nothing) when nothing was reported."""
        return self.calls[0] if self.calls else ("healthy", 0.0)


def score(sc: Scenario, calls: Sequence[tuple[str, float]], declinable: str,
          hidden: Sequence[str] = ()) -> tuple[bool, bool]:
    """``(type right, location right)`` of the reported calls.

    Healthy or declinable: right when nothing is reported. One fault: the top call has its
    type (location: its component). Unbalance plus a bearing fault: both are reported
    (location: the bearing fault's component is reported); a fault in ``hidden`` (no method
    can see it from the scenario's sensors: outer-race waviness without a baseline) is not
    required, the other is (location: its component). Declinable :data:`BELOW_NOISE` (the
    fault changes no line by more than the noise): right when nothing is reported, and
    right too when the top call is the injected fault (type; location: its component).
    """
    types = [t for t, _ in calls]
    if sc.faults and declinable == BELOW_NOISE and len(sc.faults) == 1 and types:
        return types[0] == sc.faults[0], location(types[0]) == location(sc.faults[0])
    if not sc.faults or declinable:
        ok = not calls
        return ok, ok
    if len(sc.faults) == 1:
        top = types[0] if types else "healthy"
        return top == sc.faults[0], bool(types) and location(top) == location(sc.faults[0])
    required = [f for f in sc.faults if f not in hidden]
    both = all(f in types for f in required)
    where = sc.primary if sc.primary in required else required[-1]
    return both, location(where) in {location(t) for t in types}


def cage_start_angle_rad(n_balls: int) -> float:
    """Cage angle at t = 0 that puts a ball at the bottom of the housing (rad).

    Any start angle is a physical state; this one is the symmetric rest of the journal on
    one ball, the start the 8-ball JIS 6306 has at angle 0. With an odd ball count at angle 0
    (the 7-ball 6305-like geometry) no ball lies at the bottom and a journal with a large gap
    rests between two balls off-centre: the simulator's static Newton solve then did not
    converge from γ0 ≈ 25 µm (7 balls) and 60 µm (9 balls) on (residual 28.4 N, 4 % of the
    draws), while from this angle it converges for gaps of 5–100 µm on all three geometries.
    The bottom is the direction −y (gravity), i.e. the angle 3π/2 modulo the ball pitch.
    """
    return float((1.5 * math.pi) % (2.0 * math.pi / n_balls))


def scenario_params(sc: Scenario, *, faulty: bool = True):
    """Simulator parameters (``SimParams``) of the scenario's machine, with its condition
    (``faulty``) or healthy (the twin: the residual unbalance only)."""
    from rotor_sim_node.params import SimParams

    preset, bearing = GEOMETRIES[sc.geometry]
    updates: dict[str, Any] = {**bearing, "radial_gap_m": sc.gap_m,
                               "shaft_speed_hz": sc.speed_hz, "eccentricity_m": sc.residual_m,
                               "cage_initial_angle_rad":
                                   cage_start_angle_rad(_n_balls(sc.geometry))}
    if faulty:
        updates.update(sc.overrides)
    return SimParams.from_preset(preset, **updates)


def _simulate(sc: Scenario, faulty: bool, fs: float, duration_s: float, discard_s: float):
    from rotor_sim_node.ball_rotor import simulate

    return simulate(scenario_params(sc, faulty=faulty), duration_s, fs, discard_s,
                    with_acceleration="a" in sc.sensors)


def _clean_blocks(chunk, sc: Scenario):
    """Noise-free vibration blocks of the sensor set, and the shaft reference."""
    from rotor_sim_node.chunk import chunk_to_records
    from rotorcm.signals import Quantity

    disp, vel, shaft = chunk_to_records(chunk, start_ns=0)
    blocks = [disp]
    if "v" in sc.sensors:
        blocks.append(vel)
    if "a" in sc.sensors:
        blocks.append(dataclasses.replace(disp, quantity=Quantity.ACCELERATION,
                                          unit=Quantity.ACCELERATION.si_unit,
                                          samples=chunk.acceleration))
    return blocks, shaft


def strongest_change_db(faulty, reference, sc: Scenario, *, window_s: float,
                        overlap: float = 0.5) -> float:
    """Strongest line the fault changes, over the drawn sensor noise floor (dB).

    For every channel of every quantity of the sensor set: the Welch amplitude spectrum
    (the analyzer's segment ``window_s``, ``overlap`` and Hann window, no detrending so a
    static shift counts as the 0 Hz line) of the noise-free difference faulty − reference,
    over every bin from 0 Hz to Nyquist (the envelope analysis uses the whole band), against
    the median amplitude of the same spectrum of the drawn sensor noise (Gaussian,
    ``noise_frac`` × the channel's RMS, seeded from the scenario). The difference of the
    complex responses bounds the change of every line level from above, so the criterion
    errs towards "detectable". ``+inf`` without sensor noise.
    """
    from fault_analyzer_node.spectra import amplitude_spectrum

    if sc.noise_frac <= 0.0:
        return math.inf
    fb, _ = _clean_blocks(faulty, sc)
    rb, _ = _clean_blocks(reference, sc)
    rng = np.random.default_rng([sc.seed, 1])
    best = -math.inf
    for f, r in zip(fb, rb, strict=True):
        x = np.asarray(f.samples, dtype=np.float64)
        d = x - np.asarray(r.samples, dtype=np.float64)
        nps = min(x.shape[1], max(16, round(window_s * f.sample_rate_hz)))
        sigma = sc.noise_frac * np.std(x, axis=1, keepdims=True)
        noise = sigma * rng.standard_normal(x.shape)
        ad = np.asarray(amplitude_spectrum(d, f.sample_rate_hz, nperseg=nps, overlap=overlap,
                                           detrend=False).amplitude).reshape(x.shape[0], -1)
        an = np.asarray(amplitude_spectrum(noise, f.sample_rate_hz, nperseg=nps,
                                           overlap=overlap, detrend=False).amplitude
                        ).reshape(x.shape[0], -1)
        floor = np.median(an, axis=1)
        ok = floor > 0
        if not ok.all():
            return math.inf
        best = max(best, float(np.max(20 * np.log10(np.maximum(ad.max(axis=1), 1e-300)
                                                    / floor))))
    return best


def _blocks(chunk, sc: Scenario, rng: np.random.Generator):
    """Vibration blocks of the sensor set with noise, and the shaft reference."""
    blocks, shaft = _clean_blocks(chunk, sc)
    noisy = []
    for b in blocks:
        x = np.asarray(b.samples, dtype=np.float64)
        sigma = sc.noise_frac * np.std(x, axis=1, keepdims=True)
        noisy.append(dataclasses.replace(b, samples=x + sigma * rng.standard_normal(x.shape)))
    return noisy, shaft


def run_scenario(sc: Scenario, *, sample_rate_hz: float = 20000.0,
                 calibrated: bool = True, on_diagnosis: Any = None) -> Outcome:
    """Simulate, analyse and score one scenario (never raises: failures become ``error``).

    The calls carry the analyzer's default confidences (the shipped calibration map,
    ``calibrated=True``) or, with ``calibrated=False``, the rules' scores; the scores are
    kept in ``scores`` either way (the input of ``bench/fit_confidence_calibration.py``;
    :func:`calibrated_outcome` applies another map afterwards, exactly: the map is monotone
    and ranking and reporting are decided on the scores).

    ``on_diagnosis(scenario, diagnosis, blocks)``, when given, is called with the analysed
    blocks and the diagnosis (bench/size_accuracy.py fits it); its result is ``extra``."""
    from fault_analyzer_node.analysis import AnalyzerConfig, analyze
    from fault_analyzer_node.unbalance import RotorModel
    from fault_analyzer_node.vc_baseline import VcBaseline
    from rotorcm.bearings import load_preset, load_preset_table

    t0 = time.perf_counter()
    out = Outcome(sc)
    try:
        turns = 150
        duration = max(3.0, turns / sc.speed_hz)
        discard = max(0.5, 50 / sc.speed_hz)
        faulty = _simulate(sc, True, sample_rate_hz, duration, discard)
        twin = _simulate(sc, False, sample_rate_hz, duration, discard)
        # the reference of the bearing fault of a two-fault run: the unbalance-only twin
        pair = len(sc.faults) == 2
        unb = (_simulate(dataclasses.replace(sc, faults=sc.faults[:1], overrides={
            k: v for k, v in sc.overrides.items() if k == "eccentricity_m"}), True,
            sample_rate_hz, duration, discard) if pair else twin)
        window_s = min(max(1.0, 75.0 / sc.speed_hz), duration / 2)

        def no_effect(ref_run) -> bool:
            diff = np.sqrt(np.mean((faulty.displacement - ref_run.displacement) ** 2))
            ref = np.sqrt(np.mean((ref_run.displacement
                                   - ref_run.displacement.mean(axis=1, keepdims=True)) ** 2))
            return bool(diff <= NO_EFFECT_REL * ref)

        if sc.faults:
            out.change_db = strongest_change_db(faulty, unb, sc, window_s=window_s)
        below_noise = out.change_db < BELOW_NOISE_DB
        if sc.faults and no_effect(twin):
            out.declinable = "no effect on the response (identical to the healthy twin)"
        elif pair and no_effect(unb):
            # a bearing fault that changes nothing beside the unbalance (an odd-order ball
            # waviness): the run is scored on the unbalance alone
            out.hidden = sc.faults[1:]
            out.hidden_reason = ("no effect beside the unbalance (identical to the "
                                 "unbalance-only twin)")
        elif sc.faults == ("outer_race_waviness",) and not sc.baseline:
            out.declinable = "outer-race waviness without a baseline adds no line"
        elif "outer_race_waviness" in sc.faults and not sc.baseline:
            # the same physics beside an unbalance: only the unbalance can be diagnosed
            out.hidden = ("outer_race_waviness",)
            out.hidden_reason = "no line without a baseline"
        elif below_noise and not pair:
            out.declinable = BELOW_NOISE
        elif below_noise:
            out.hidden = sc.faults[1:]
            out.hidden_reason = ("no line changed beside the unbalance by more than the "
                                 "sensor noise")
        preset, geo = GEOMETRIES[sc.geometry]
        bearing = load_preset(preset, **geo, radial_gap_m=sc.gap_m)
        # the machine model a simulated bag carries (custom_data), as rotorcm analyze uses it
        rotor = RotorModel.from_mapping(load_preset_table(preset)["rotor"])
        cfg = AnalyzerConfig(window_s=window_s,
                             journal_channels=(("journal_l_x", "journal_l_y", "journal_r_x",
                                                "journal_r_y") if sc.journal else ()),
                             rotor=rotor)
        if not calibrated:
            cfg = dataclasses.replace(cfg, calibration=None)
        rng = np.random.default_rng(sc.seed)
        blocks, shaft = _blocks(faulty, sc, rng)
        baseline = None
        if sc.baseline:  # one per quantity of the sensor set, as rotorcm analyze --baseline
            tb, tshaft = _blocks(twin, sc, rng)
            baseline = [VcBaseline.from_diagnosis(analyze(b, bearing=bearing, shaft=tshaft,
                                                          config=cfg), source="healthy twin")
                        for b in tb]
        d = analyze(blocks, bearing=bearing, shaft=shaft, config=cfg, baseline=baseline)
        out.calls = [(h.type.value, float(h.confidence)) for h in d.faults]
        out.scores = [float(h.rule_score) for h in d.faults]
        out.confidence_basis = d.confidence_basis
        out.motion = d.motion.label
        out.type_right, out.location_right = score(sc, out.calls, out.declinable, out.hidden)
        if on_diagnosis is not None:
            out.extra = on_diagnosis(sc, d, blocks)
    except Exception as exc:  # a benchmark records every failure
        out.error = f"{type(exc).__name__}: {exc}"
    out.wall_s = time.perf_counter() - t0
    return out


def scenario_context(sc: Scenario) -> str:
    """Evidence-context key (``CalibrationContext.key``) of the analyzer's run of ``sc``:
    its sensor set, baseline and journal probes, the rotor model known."""
    from fault_analyzer_node.calibration import CalibrationContext

    return CalibrationContext(sc.sensors, sc.baseline, sc.journal, True).key


def calibrated_outcome(out: Outcome, maps) -> Outcome:
    """``out`` with the confidences of its calls mapped by ``maps`` (a
    :class:`~fault_analyzer_node.calibration.ConfidenceMaps`, None: the rule scores) from
    its rule scores in the scenario's context (:func:`scenario_context`); the order and the
    scoring of the calls do not change."""
    import copy

    c = copy.copy(out)
    scores = out.scores if len(out.scores) == len(out.calls) else [s for _, s in out.calls]
    ctx = scenario_context(out.scenario)
    c.calls = [(t, float(s if maps is None else maps(t, s, ctx, rank)))
               for rank, ((t, _), s) in enumerate(zip(out.calls, scores, strict=True))]
    c.scores = list(scores)
    c.confidence_basis = "score" if maps is None else f"calibrated ({ctx})"
    return c


def outcome_record(out: Outcome) -> dict[str, Any]:
    """JSON-able record of an outcome (the rows ``bench/diagnosis_accuracy.py --save-rows``
    writes and ``bench/fit_confidence_calibration.py --from-rows`` reads)."""
    def num(x: float) -> float | None:
        return float(x) if math.isfinite(x) else None

    return {"scenario": dataclasses.asdict(out.scenario),
            "calls": [[t, c] for t, c in out.calls], "scores": list(out.scores),
            "declinable": out.declinable, "type_right": out.type_right,
            "location_right": out.location_right, "motion": out.motion, "wall_s": out.wall_s,
            "error": out.error, "hidden": list(out.hidden), "hidden_reason": out.hidden_reason,
            "change_db": num(out.change_db), "change_db_inf": out.change_db == math.inf,
            "confidence_basis": out.confidence_basis}


def outcome_from_record(rec: dict[str, Any]) -> Outcome:
    """The :class:`Outcome` of :func:`outcome_record` (``extra`` is not kept). A record
    without ``scores`` (written with the rule scores as confidences) takes its calls'
    confidences as the scores."""
    sc = dict(rec["scenario"])
    sc["faults"] = tuple(sc["faults"])
    calls = [(str(t), float(c)) for t, c in rec["calls"]]
    change = rec.get("change_db")
    return Outcome(Scenario(**sc), calls=calls, declinable=rec.get("declinable", ""),
                   type_right=bool(rec.get("type_right")),
                   location_right=bool(rec.get("location_right")),
                   motion=rec.get("motion", ""), wall_s=float(rec.get("wall_s", 0.0)),
                   error=rec.get("error", ""), hidden=tuple(rec.get("hidden", ())),
                   hidden_reason=rec.get("hidden_reason", ""),
                   change_db=(math.inf if rec.get("change_db_inf") else
                              float(change) if change is not None else math.nan),
                   scores=[float(x) for x in rec.get("scores", [c for _, c in calls])],
                   confidence_basis=rec.get("confidence_basis", ""))


def _ece(pairs: Sequence[tuple[float, bool]], bins: int = 10) -> tuple[float, list[str]]:
    """Expected calibration error and the reliability-table rows of (confidence, right)."""
    rows: list[str] = []
    if not pairs:
        return 0.0, rows
    c = np.array([p[0] for p in pairs])
    r = np.array([p[1] for p in pairs], dtype=float)
    ece = 0.0
    for b in range(bins):
        lo, hi = b / bins, (b + 1) / bins
        m = (c >= lo) & ((c < hi) if b < bins - 1 else (c <= hi))
        if not m.any():
            continue
        acc, conf = float(r[m].mean()), float(c[m].mean())
        ece += m.sum() / c.size * abs(acc - conf)
        rows.append(f"  [{lo:.1f}, {hi:.1f}{']' if b == bins - 1 else ')'}  n {int(m.sum()):4d}"
                    f"  mean confidence {conf:.2f}  right {acc:.2f}")
    return ece, rows


def summarize(outcomes: Iterable[Outcome]) -> tuple[list[str], dict[str, float]]:
    """Report lines (confusion matrix, accuracy per size decile, reliability table, the
    failures) and the headline figures."""
    outs = list(outcomes)
    ran = [o for o in outs if not o.error]
    lines: list[str] = []
    failed = [o for o in outs if o.error]
    if failed:
        lines.append(f"scenarios that failed to run: {len(failed)}")
        lines += [f"  {o.scenario.describe()}: {o.error}" for o in failed[:10]]
    decl = [o for o in ran if o.declinable]
    lines.append(f"declinable scenarios (right when the analyzer declines): {len(decl)}")
    for why, n in Counter(o.declinable for o in decl).items():
        right = sum(o.type_right for o in decl if o.declinable == why)
        lines.append(f"  {n:3d} {why}; "
                     + ("right (declined or the injected fault called) in "
                        if why == BELOW_NOISE else "declined in ") + f"{right}")
        if why == BELOW_NOISE:
            by = Counter(o.scenario.label for o in decl if o.declinable == why)
            lines.append("      " + ", ".join(f"{t} {k}" for t, k in sorted(by.items())))
    part = [o for o in ran if o.hidden]
    if part:
        lines.append(f"two-fault runs scored on the unbalance alone: {len(part)}")
    for why in sorted({o.hidden_reason for o in part}):
        row = [o for o in part if o.hidden_reason == why]
        names = ", ".join(sorted({h for o in row for h in o.hidden}))
        lines.append(f"  {len(row):3d} without their {names} ({why}); right in "
                     f"{sum(o.type_right for o in row)}")
    diag = [o for o in ran if not o.declinable]
    # confusion matrix: truth label x top call
    calls = sorted({o.top[0] for o in diag} | {"healthy"})
    truths = sorted({o.scenario.label for o in diag})
    width = max(len(t) for t in [*truths, "truth \\ top call"]) + 1
    lines.append("confusion (rows truth, columns top call; diagnosable scenarios):")
    abbrev = {c: "".join(w[0] for w in c.split("_")) for c in calls}
    lines.append(" " * width + " ".join(f"{abbrev[c]:>4s}" for c in calls) + "   right")
    for t in truths:
        row = [o for o in diag if o.scenario.label == t]
        cnt = Counter(o.top[0] for o in row)
        lines.append(f"{t:<{width}s}" + " ".join(f"{cnt.get(c, 0):4d}" for c in calls)
                     + f"   {sum(o.type_right for o in row)}/{len(row)}")
    lines.append("  columns: " + ", ".join(f"{abbrev[c]} = {c}" for c in calls))
    # per size decile
    lines.append("type accuracy per size decile of the primary fault (faulty, diagnosable):")
    faulty = [o for o in diag if o.scenario.faults]
    for k in range(10):
        row = [o for o in faulty if k / 10 <= o.scenario.size_u < (k + 1) / 10
               or (k == 9 and o.scenario.size_u == 1.0)]
        if row:
            lines.append(f"  decile {k}: {sum(o.type_right for o in row)}/{len(row)}")
    per_type: dict[str, list[Outcome]] = defaultdict(list)
    for o in diag:
        per_type[o.scenario.primary].append(o)
    lines.append("type accuracy per primary condition (upper 80 % of each size range):")
    for t, row in sorted(per_type.items()):
        up = [o for o in row if o.scenario.size_u >= 0.2]
        lines.append(f"  {t:24s} {sum(o.type_right for o in up)}/{len(up)}")
    motions = Counter(o.motion for o in ran)
    lines.append("motion types of the analysed windows: "
                 + ", ".join(f"{m} {n}" for m, n in motions.most_common()))
    pairs = [(c, t in o.scenario.faults) for o in ran for t, c in o.calls]
    ece, rel = _ece(pairs)
    lines.append("reliability of the reported hypotheses (right = an injected fault type):")
    lines += rel
    upper = [o for o in ran if o.scenario.size_u >= 0.2]
    healthy = [o for o in ran if not o.scenario.faults]
    figures = {
        "type_accuracy": float(np.mean([o.type_right for o in upper])) if upper else math.nan,
        "location_accuracy": (float(np.mean([o.location_right for o in upper]))
                              if upper else math.nan),
        "type_accuracy_all": float(np.mean([o.type_right for o in ran])) if ran else math.nan,
        "confidently_wrong": (float(np.mean([
            o.top[1] >= CONFIDENT and o.calls and not any(
                location(o.top[0]) == location(f) for f in o.scenario.faults)
            for o in ran])) if ran else math.nan),
        "false_alarm": (float(np.mean([any(c >= WARN_CONFIDENCE for _, c in o.calls)
                                       for o in healthy])) if healthy else math.nan),
        "ece": ece,
        "failed": float(len(failed)),
    }
    wrong = [o for o in diag if not o.type_right]
    if wrong:
        lines.append(f"wrong calls ({len(wrong)}):")
        lines += [f"  {o.scenario.describe()} (strongest change {o.change_db:+.0f} dB over "
                  "the noise) -> " + (", ".join(f"{t} {c:.2f}" for t, c in o.calls)
                                      or "healthy")
                  for o in wrong]
    return lines, figures
