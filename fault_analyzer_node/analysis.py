"""Top level of the analyzer: one call from vibration records to a :class:`Diagnosis`.

``analyze(block, shaft, bearing, config)`` runs, per record:

1. amplitude spectrum (Welch, ``config.window_s`` segments) of every channel, peaks above the
   moving-median floor, kinematic labels (:mod:`~fault_analyzer_node.families`);
2. for acceleration records, squared envelope spectra of the analysis channel in three
   views (raw band, cepstrum pre-whitened, fast-kurtogram band) and the defect-family
   scores (:mod:`~fault_analyzer_node.classify`);
3. Poincaré section once per turn (keyphasor instants, or the shaft period from
   ``shaft_hz``) and the motion type (:mod:`~fault_analyzer_node.motion`);
4. hypotheses sorted by confidence; those below ``report_confidence`` are dropped
   (``faults == []`` means healthy, when a verdict was given).

Before any of it, :func:`analyze` checks the sensor (:mod:`~fault_analyzer_node.sensor_health`:
non-finite samples, flat line, clipping, dropouts) and the record length (at least
``config.min_turns`` shaft turns, docs/model.md §8 check 20). A record that fails either gets a
:class:`Diagnosis` without a fault verdict: ``faults == []``, ``no_verdict`` says why, the
reason is in ``notes`` and ``healthy`` is False.

The JSON contract of :meth:`Diagnosis.as_dict` is the one of ``rotorcm analyze --json``:
``shaft_hz, vc_hz, motion, faults[{type, confidence, severity, evidence}], peaks[{freq_hz,
amplitude, label}], bearing``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from fault_analyzer_node.calibration import (
    CalibrationContext,
    ConfidenceMaps,
    default_calibration,
)
from fault_analyzer_node.classify import (
    ClassifierThresholds,
    DefectScore,
    FaultType,
    Hypothesis,
    LabelledPeak,
    classify_defects,
    classify_fluid_film,
    journal_excursion_m,
    score_defects,
)
from fault_analyzer_node.clearance import (
    bearing_load_n,
    hertz_deflection_m,
    vc_modulation_evidence,
)
from fault_analyzer_node.envelope import envelope_views, squared_envelope_spectrum
from fault_analyzer_node.evidence import (
    BaselineDelta,
    CombEvidence,
    JournalEvidence,
    LineKind,
    baseline_deltas,
    comb_evidence,
    nonsynchronous_line_share,
    spall_lattice_evidence,
)
from fault_analyzer_node.families import Family, Line, kinematic_lines, label_peaks, match_lines
from fault_analyzer_node.impulsive import Impulsiveness, measure_impulsiveness
from fault_analyzer_node.keyphasor import fill_keyphasor_gaps, shaft_speed_from_keyphasors
from fault_analyzer_node.levels import OverallLevels, SeverityConfig, overall_levels
from fault_analyzer_node.motion import (
    Motion,
    MotionKind,
    MotionThresholds,
    line_evidence,
    line_power_fraction,
    section_motion,
)
from fault_analyzer_node.peaks import find_peaks
from fault_analyzer_node.poincare import poincare_section
from fault_analyzer_node.position import (
    LOAD_AXIS_CHANNELS,
    ChannelStatics,
    StaticShift,
    channel_statics,
    shift_from_baseline,
    shift_from_nominal,
)
from fault_analyzer_node.rules import (
    DistributedEvidence,
    arbitrate,
    distributed_hypotheses,
    outer_spall_from_impacts,
    peak_evidence,
)
from fault_analyzer_node.sensor_health import SensorHealth, SensorLimits, check_samples
from fault_analyzer_node.spectra import Spectrum, Window, amplitude_spectrum
from fault_analyzer_node.stationarity import nonstationary_reason
from fault_analyzer_node.synchronous import remove_synchronous
from fault_analyzer_node.unbalance import RotorModel, UnbalanceEstimate, estimate_eccentricity
from fault_analyzer_node.vc_baseline import (
    VcBaseline,
    outer_waviness_hypothesis,
    vc_harmonic_levels,
)
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import ParameterError, SignalError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock
from rotorcm.validation import check_int, check_range

__all__ = [
    "AnalyzerConfig",
    "Diagnosis",
    "analyze",
    "analyze_samples",
    "evidence_context",
    "line_power_fraction",
    "merge_hypotheses",
]


@dataclass(frozen=True, slots=True)
class AnalyzerConfig:
    """Analyzer parameters (validated; SI units).

    Attributes
    ----------
    window_s : float
        Welch segment length of the amplitude spectra (s); resolution 1/window_s. Use
        ≥ 100 shaft turns to separate VC from 3X (docs/model.md §8 check 20).
    overlap : float
        Welch overlap fraction in [0, 0.95].
    window : Window
        Analysis window.
    slip : float
        Allowed relative deviation of bearing frequencies from kinematics (0–0.1).
    n_harmonics : int
        Harmonics per defect family.
    max_peaks : int
        Peaks kept per spectrum (strongest).
    envelope : bool or None
        Envelope (localized defect) analysis: None = only for acceleration records.
    kurtogram_level : int
        Deepest fast-kurtogram level.
    envelope_max_s : float
        At most this many seconds of the record enter the envelope views (s).
    thresholds : ClassifierThresholds
        Classification scales and thresholds.
    motion : MotionThresholds
        Motion-type thresholds.
    fluid_film : bool
        The shaft runs in a fluid-film (gas or oil journal) bearing: no rolling-element
        lines exist, only shaft harmonics and subsynchronous whirl are labelled and scored
        (:func:`~fault_analyzer_node.classify.classify_fluid_film`); ``bearing`` is ignored.
    journal_channels : tuple of str
        ``(x, y)`` pairs of DC-coupled displacement channels that measure the journal centre
        from the bearing-housing centre (e.g. ``("journal_l_x", "journal_l_y",
        "journal_r_x", "journal_r_y")`` of the simulator). When given, excessive clearance
        is judged from the journal excursion against the nominal radial gap
        (:func:`~fault_analyzer_node.classify.journal_excursion_m`); empty = not measured.
    baseline_speed_tol : float
        A healthy VC baseline (outer-race waviness) is used only within this relative
        difference of shaft speed from the baseline run (–, 0–0.5): VC amplitudes follow the
        rotor's resonances. Simulated healthy JIS 6306 rotor, 1000–3600 rpm: 1 % off moves a
        VC harmonic by at most 3.8 dB, 2 % off by up to 5.8 dB, next to the 6 dB alarm.
    rotor : RotorModel or None
        Disc mass, shaft law and damping of the monitored rotor: with DC-coupled probes at
        the disc and both journals (:data:`~fault_analyzer_node.unbalance.ROTOR_CHANNELS`)
        the disc's mass eccentricity is measured from its force balance
        (:func:`~fault_analyzer_node.unbalance.estimate_eccentricity`) and unbalance is
        reported only above ``unbalance_alarm_m``; None = judged from the lines only.
    unbalance_alarm_m : float
        Permissible residual eccentricity of the disc (m) [A]: 10 µm, i.e. the ISO 21940-11
        grade G 2.5 at 2400 rpm (G 6.3 at 6000 rpm); set it from the machine's balance
        tolerance.
    min_turns : float
        Shaft turns a record must hold for a fault verdict (≥ 3): fewer cannot part VC from
        3X (bin < 0.02 f_s needs ≥ 50 turns, docs/model.md §8 check 20); a shorter record is
        analysed (spectra, peaks) but gets no verdict and a note.
    sensor : SensorLimits
        Thresholds of the sensor-health checks (:mod:`~fault_analyzer_node.sensor_health`).
    severity : SeverityConfig
        Machine group, foundation and band of the overall levels and the ISO 20816 zone
        (:mod:`~fault_analyzer_node.levels`).
    calibration : ConfidenceMaps or None
        Monotone maps (per fault type and evidence context) from a rule's score to the
        reported confidence (:mod:`~fault_analyzer_node.calibration`). Default: the shipped
        map (``default_calibration()``, fitted on simulated machines by
        ``bench/fit_confidence_calibration.py``), applied to runs inside its domain (a
        displacement record and the rotor model, as its fitting population; others get the
        scores, :attr:`Diagnosis.confidence_basis` says why). None = opt out: the rules'
        scores are reported as confidences.
    """

    window_s: float = 1.0
    overlap: float = 0.5
    window: Window = Window.HANN
    slip: float = 0.02
    n_harmonics: int = 4
    max_peaks: int = 40
    envelope: bool | None = None
    kurtogram_level: int = 6
    envelope_max_s: float = 10.0
    thresholds: ClassifierThresholds = field(default_factory=ClassifierThresholds)
    motion: MotionThresholds = field(default_factory=MotionThresholds)
    fluid_film: bool = False
    journal_channels: tuple[str, ...] = ()
    rotor: RotorModel | None = None
    unbalance_alarm_m: float = 10e-6
    baseline_speed_tol: float = 0.01
    min_turns: float = 50.0
    sensor: SensorLimits = field(default_factory=SensorLimits)
    severity: SeverityConfig = field(default_factory=SeverityConfig)
    calibration: ConfidenceMaps | None = field(default_factory=default_calibration)

    def __post_init__(self) -> None:
        check_range("window_s", self.window_s, 0.0, 3600.0, lo_open=True)
        check_range("overlap", self.overlap, 0.0, 0.95)
        if not isinstance(self.window, Window):
            raise ParameterError("window", self.window, ", ".join(w.name for w in Window))
        check_range("slip", self.slip, 0.0, 0.1)
        check_int("n_harmonics", self.n_harmonics, 1, 50)
        check_int("max_peaks", self.max_peaks, 1, 10_000)
        if self.envelope not in (None, True, False):
            raise ParameterError("envelope", self.envelope, "None, True or False")
        check_int("kurtogram_level", self.kurtogram_level, 1, 10)
        check_range("envelope_max_s", self.envelope_max_s, 0.0, 3600.0, lo_open=True)
        if not isinstance(self.fluid_film, bool):
            raise ParameterError("fluid_film", self.fluid_film, "True or False")
        jc = self.journal_channels
        if (not isinstance(jc, tuple) or len(jc) % 2
                or not all(isinstance(c, str) and c for c in jc)):
            raise ParameterError("journal_channels", jc, "a tuple of (x, y) channel-name pairs")
        check_range("baseline_speed_tol", self.baseline_speed_tol, 0.0, 0.5)
        check_range("min_turns", self.min_turns, 3.0, 1e6)
        if self.rotor is not None and not isinstance(self.rotor, RotorModel):
            raise ParameterError("rotor", self.rotor, "a RotorModel or None")
        check_range("unbalance_alarm_m", self.unbalance_alarm_m, 0.0, 1e-2, lo_open=True)
        if not isinstance(self.sensor, SensorLimits):
            raise ParameterError("sensor", self.sensor, "a SensorLimits")
        if not isinstance(self.severity, SeverityConfig):
            raise ParameterError("severity", self.severity, "a SeverityConfig")
        if self.calibration is not None and not isinstance(self.calibration, ConfidenceMaps):
            raise ParameterError("calibration", self.calibration, "a ConfidenceMaps or None")


@dataclass(frozen=True, slots=True)
class Diagnosis:
    """Result of :func:`analyze` (see the module docstring for the JSON contract).

    Attributes
    ----------
    shaft_hz, vc_hz : float
        Shaft speed and VC frequency (Hz).
    motion : Motion
        Motion type and indicators.
    faults : list of Hypothesis
        Most likely first; empty = healthy.
    peaks : list of dict
        ``{freq_hz, amplitude, label, snr, spectrum, channel}``, strongest first
        (``spectrum`` is ``amplitude`` or ``envelope``).
    bearing : dict
        Preset name and geometry used.
    channel : str
        Channel analysed for faults.
    window_s : float
        Analysed record length (s).
    spectra : dict
        ``amplitude`` (all channels) and the envelope views (not in the JSON).
    all_hypotheses : list of Hypothesis
        Every hypothesis before the report threshold (for merging; not in the JSON).
    quantity : Quantity
        Measured quantity of the record.
    vc_levels : dict
        ``{channel: {q: amplitude}}`` of the ``q·f_vc`` lines of every channel
        (:func:`~fault_analyzer_node.vc_baseline.vc_harmonic_levels`) where the distributed
        rules ran (not for acceleration envelope records, not for fluid-film bearings); a
        healthy run's make a :class:`~fault_analyzer_node.vc_baseline.VcBaseline`.
    notes : list of str
        Why a given input was not used (e.g. a baseline at another speed), why no verdict
        was given.
    sensor : SensorHealth
        Sensor checks of the record(s) (``rotorcm analyze --json``: ``sensor``).
    no_verdict : str
        Why the record got no fault verdict (sensor fault, too short); "" = a verdict.
    unbalance : UnbalanceEstimate or None
        The disc's eccentricity from its force balance (rotor known).
    envelope_db : dict
        ``{view: {fault type: dB}}`` envelope family energies (acceleration records).
    evidence : tuple of CombEvidence
        Every kinematic family on every channel of the record (not in the JSON).
    baseline_deltas : tuple of BaselineDelta
        The VC harmonics against the healthy baseline (not in the JSON).
    levels : OverallLevels or None
        Overall levels per channel and the ISO 20816 zone (``rotorcm analyze --json``:
        ``overall``, ``iso20816``); None for a record that failed the sensor checks.
    statics : dict
        ``{channel: ChannelStatics}`` mean and AC RMS of every channel of a displacement
        record (:mod:`~fault_analyzer_node.position`; a healthy run's make the static
        reference of a :class:`~fault_analyzer_node.vc_baseline.VcBaseline`; not in the JSON).
    confidence_basis : str
        What the reported confidences are: ``calibrated (<context>)`` (the map of the
        rule score in that evidence context, :mod:`~fault_analyzer_node.calibration`), or
        ``score (<why>)`` (the rules' scores: calibration off, or the run outside the map's
        domain). ``rotorcm analyze --json``: ``confidence_basis``.
    """

    shaft_hz: float
    vc_hz: float
    motion: Motion
    faults: list[Hypothesis]
    peaks: list[dict[str, Any]]
    bearing: dict[str, object]
    channel: str
    window_s: float
    spectra: dict[str, Spectrum] = field(default_factory=dict, repr=False)
    all_hypotheses: list[Hypothesis] = field(default_factory=list, repr=False)
    quantity: Quantity = Quantity.DISPLACEMENT
    vc_levels: dict[str, dict[int, float]] = field(default_factory=dict, repr=False)
    notes: list[str] = field(default_factory=list)
    sensor: SensorHealth = field(default_factory=SensorHealth)
    no_verdict: str = ""
    unbalance: UnbalanceEstimate | None = None
    envelope_db: dict[str, dict[str, float]] = field(default_factory=dict, repr=False)
    evidence: tuple[CombEvidence, ...] = field(default=(), repr=False)
    baseline_deltas: tuple[BaselineDelta, ...] = field(default=(), repr=False)
    levels: OverallLevels | None = None
    statics: dict[str, ChannelStatics] = field(default_factory=dict, repr=False)
    confidence_basis: str = ""

    @property
    def has_verdict(self) -> bool:
        """True when the record was fit for a fault verdict (sensor sound, long enough)."""
        return not self.no_verdict

    @property
    def healthy(self) -> bool:
        """True when a verdict was given and no fault hypothesis is left."""
        return not self.faults and not self.no_verdict

    def as_dict(self) -> dict[str, Any]:
        """JSON contract of ``rotorcm analyze --json`` (``overall`` and ``iso20816`` when
        the levels exist)."""
        out = {
            "shaft_hz": round(self.shaft_hz, 6),
            "vc_hz": round(self.vc_hz, 6),
            "motion": self.motion.label,
            "faults": [h.as_dict() for h in self.faults],
            "peaks": [{"freq_hz": round(float(p["freq_hz"]), 4),
                       "amplitude": float(p["amplitude"]), "label": p["label"]}
                      for p in self.peaks],
            "bearing": self.bearing,
        }
        if self.levels is not None:
            out["overall"] = self.levels.overall_dict()
            out["iso20816"] = self.levels.iso_dict()
        return out

    def as_json(self, notes: Sequence[str] | None = None) -> dict[str, object]:
        """``rotorcm analyze --json``: :meth:`as_dict` plus ``sensor: {status, problems[]}``
        and ``notes[]`` (default :attr:`notes`; the CLI adds the bag reader's notes)."""
        out = {**self.as_dict(), "sensor": self.sensor.as_dict(),
               "notes": list(self.notes if notes is None else notes)}
        if self.confidence_basis:
            out["confidence_basis"] = self.confidence_basis
        if self.unbalance is not None:
            u = self.unbalance
            out["unbalance"] = {"eccentricity_m": u.eccentricity_m,
                                "grade_mm_s": round(u.grade_mm_s, 4),
                                "phase_rad": round(u.phase_rad, 4)}
        return out


def _keyphasor_s(shaft: ShaftReference | None, block: VibrationBlock) -> np.ndarray | None:
    """Keyphasor instants relative to the block (s), lost revolutions restored."""
    if shaft is None or shaft.keyphasor_ns.size < 2:
        return None
    return fill_keyphasor_gaps((shaft.keyphasor_ns - block.stamp_ns).astype(np.float64) * 1e-9)


def merge_hypotheses(groups: Sequence[Sequence[Hypothesis]],
                     th: ClassifierThresholds) -> list[Hypothesis]:
    """Merge the hypotheses of several records of one machine (most likely first): the one
    arbitration, :func:`~fault_analyzer_node.rules.arbitrate` (scores, not calibrated)."""
    return arbitrate(groups, th)


def evidence_context(quantities: Sequence[Quantity], cfg: AnalyzerConfig, *,
                        channel_names: Sequence[str] = (), baseline: bool = False
                        ) -> CalibrationContext:
    """The evidence context of a run for the confidence maps: its measured quantities,
    whether a healthy baseline serves it, whether the journal probes of
    ``cfg.journal_channels`` are among the displacement record's ``channel_names``, and
    whether the rotor model is known."""
    sensors = "".join(c for c, q in (("d", Quantity.DISPLACEMENT), ("v", Quantity.VELOCITY),
                                     ("a", Quantity.ACCELERATION)) if q in quantities)
    journal = bool(cfg.journal_channels) and set(cfg.journal_channels) <= set(channel_names)
    return CalibrationContext(sensors or "d", baseline, journal, cfg.rotor is not None)


def _report(groups: Sequence[Sequence[Hypothesis]], cfg: AnalyzerConfig,
            context: CalibrationContext | None = None) -> tuple[list[Hypothesis], str]:
    """Stage 5: arbitration, then the calibrated confidence of each reported hypothesis
    (its rule score kept as ``score``; which are reported is decided on the score), and the
    confidence basis (:attr:`Diagnosis.confidence_basis`). ``context`` None: the scores."""
    faults = arbitrate(groups, cfg.thresholds)
    cal = cfg.calibration
    if cal is None:
        return faults, "score (calibration off)"
    if context is None:
        return faults, "score (no evidence context)"
    why = ("fluid-film bearing: the calibration population runs on rolling-element bearings"
           if cfg.fluid_film and cal.domain else cal.applies(context))
    if why:
        return faults, f"score ({why})"
    return ([replace(h, confidence=cal(h.type.value, h.confidence, context, rank),
                     score=h.confidence) for rank, h in enumerate(faults)],
            f"calibrated ({context.key})")


def analyze(
    block: VibrationBlock | Sequence[VibrationBlock],
    *,
    bearing: BearingGeometry,
    shaft: ShaftReference | None = None,
    shaft_hz: float | None = None,
    config: AnalyzerConfig | None = None,
    channel: str | None = None,
    baseline: VcBaseline | Sequence[VcBaseline] | None = None,
    stream_health: SensorHealth | None = None,
) -> Diagnosis:
    """Diagnose one machine from one or several simultaneous vibration records.

    Parameters
    ----------
    block : VibrationBlock or sequence of VibrationBlock
        Samples (channels × n), any quantity. With several records (e.g. displacement and
        acceleration of the same run) the distributed-fault rules use the displacement or
        velocity record, the envelope rules the acceleration record, and the hypotheses are
        merged by :func:`merge_hypotheses`; peaks, motion and spectra come from the first
        record.
    bearing : BearingGeometry
        Bearing whose kinematic frequencies are used.
    shaft : ShaftReference, optional
        Keyphasor instants (section instants, speed from their spacing) and/or speed.
    shaft_hz : float, optional
        Shaft speed (Hz) when there is no keyphasor; overrides ``shaft.shaft_speed_hz``.
    config : AnalyzerConfig, optional
    channel : str, optional
        Channel for the fault rules (default: the one with the largest RMS).
    baseline : VcBaseline or sequence of VcBaseline, optional
        VC-harmonic levels and lines of the same machine when healthy, at the same speed
        (``VcBaseline.from_diagnosis`` of a healthy run), one per quantity: enables
        outer-race waviness, which adds no new line (docs/model.md §4.2), and keeps the
        lines the healthy machine already had out of the waviness rules.
    stream_health : SensorHealth, optional
        Checks of the stream the record came from (sample-rate changes, lost samples,
        :func:`~fault_analyzer_node.sensor_health.check_rates` / ``check_gaps``); its
        problems count like those of the samples.

    Returns
    -------
    Diagnosis

    Raises
    ------
    SignalError
        No shaft speed available, record shorter than 3 shaft turns, unknown channel, no
        record, a record without channels or samples. (NaN samples, a dead or clipped
        sensor and a record shorter than ``config.min_turns`` give a Diagnosis without a
        verdict instead, see the module docstring.)
    """
    cfg = config or AnalyzerConfig()
    blocks = [block] if isinstance(block, VibrationBlock) else list(block)
    if not blocks:
        msg = "no vibration record given"
        raise SignalError(msg)
    kps = [_keyphasor_s(shaft, b) for b in blocks]
    if shaft_hz is not None:
        f_s = check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)
    elif kps[0] is not None:
        f_s = shaft_speed_from_keyphasors(kps[0])
    elif shaft is not None and shaft.shaft_speed_hz > 0:
        f_s = float(shaft.shaft_speed_hz)
    else:
        msg = "no shaft speed: give a ShaftReference with keyphasor instants or shaft_hz"
        raise SignalError(msg)
    sensor = stream_health or SensorHealth()
    for b in blocks:
        if not b.channel_names or b.n_samples == 0:
            msg = (f"record {b.frame_id!r} holds no data ({len(b.channel_names)} channels x "
                   f"{b.n_samples} samples)")
            raise SignalError(msg)
        if channel is not None and channel not in b.channel_names:
            msg = f"no channel {channel!r}; channels are {', '.join(b.channel_names)}"
            raise SignalError(msg)
        _check_turns(b.duration_s, f_s)
        sensor += check_samples(b.samples, b.channel_names, quantity=b.quantity, unit=b.unit,
                                limits=cfg.sensor)
    if not sensor.ok:
        return _without_verdict(blocks[0], sensor.message + "; no fault diagnosis on this data",
                                shaft_hz=f_s, bearing=bearing, channel=channel, sensor=sensor)
    turns = min(b.duration_s for b in blocks) * f_s
    short = ""
    if turns < cfg.min_turns:
        short = (f"record of {min(b.duration_s for b in blocks):.3g} s holds {turns:.1f} "
                 f"shaft turns at {f_s:.4g} Hz; a fault verdict needs at least "
                 f"{cfg.min_turns:g} (docs/model.md §8 check 20: VC apart from 3X); "
                 "no fault verdict")
    # the journal excursion and the disc's mass eccentricity (its force balance) are
    # measurements of the machine: taken from the displacement record, they serve the rules
    # of every record of the run
    baselines = ([baseline] if isinstance(baseline, VcBaseline) else list(baseline or []))
    disp = next((b for b in blocks if b.quantity is Quantity.DISPLACEMENT), None)
    excursion = unbalance = None
    if disp is not None and not cfg.fluid_film:
        if cfg.journal_channels:
            excursion = journal_excursion_m(disp.samples, disp.channel_names,
                                            cfg.journal_channels)
        if cfg.rotor is not None:
            unbalance = estimate_eccentricity(disp.samples, disp.channel_names,
                                              disp.sample_rate_hz, f_s, cfg.rotor)
    # with the rotor known, the bearing load and so the journal's Hertz deflection are known:
    # the gap itself is measured from the excursion
    deflection = None
    if excursion is not None and cfg.rotor is not None:
        r = cfg.rotor
        load = bearing_load_n(disc_mass_kg=r.disc_mass_kg, journal_mass_kg=r.journal_mass_kg,
                              gravity_m_per_s2=r.gravity_m_per_s2, shaft_hz=f_s,
                              eccentricity_m=unbalance.eccentricity_m if unbalance else 0.0)
        deflection = hertz_deflection_m(load, bearing.radial_gap_m, bearing)
    # the journals' sink along the load, against the healthy baseline or the nominal
    # machine: a measurement of the gap that serves every record of the run
    static = None
    if disp is not None and not cfg.fluid_film:
        static = _static_shift(
            channel_statics(disp.samples, disp.channel_names),
            next((x for x in baselines if x.quantity is Quantity.DISPLACEMENT), None),
            cfg, bearing, f_s)
    # localized defects from velocity when the run has no accelerometer: a spall's force
    # steps are impulsive in velocity too (fault_analyzer_node/impulsive.py)
    env_velocity = (cfg.envelope is None and not cfg.fluid_film
                    and not any(b.quantity is Quantity.ACCELERATION for b in blocks))
    cfgs = [replace(cfg, envelope=True) if env_velocity and b.quantity is Quantity.VELOCITY
            else cfg for b in blocks]
    # the impacts of a spall are judged by the envelope wherever one runs; the line-spectrum
    # ball-spall rule serves runs without it (displacement only)
    env_any = any(_envelope_on(b.quantity, c) for b, c in zip(blocks, cfgs, strict=True))
    context = evidence_context(
        [b.quantity for b in blocks], cfg,
        channel_names=disp.channel_names if disp is not None else (),
        baseline=any(x.serves(b.quantity, f_s, cfg.baseline_speed_tol)
                     for x in baselines for b in blocks))
    diags = []
    for b, kp, cfg_b in zip(blocks, kps, cfgs, strict=True):
        # a baseline serves the records of its own quantity (VC levels are in its unit)
        base = next((x for x in baselines if x.quantity is b.quantity),
                    baselines[0] if len(blocks) == 1 and len(baselines) == 1 else None)
        diags.append(analyze_samples(b.samples, b.sample_rate_hz, quantity=b.quantity,
                                     channel_names=b.channel_names, shaft_hz=f_s,
                                     keyphasor_s=kp, bearing=bearing,
                                     config=cfg_b, channel=channel, baseline=base,
                                     journal_excursion=excursion, unbalance=unbalance,
                                     hertz_deflection=deflection, static_shift=static,
                                     envelope_in_run=env_any, calibration_context=context))
    if len(diags) == 1:
        out = diags[0]
    else:
        faults, basis = _report([d.all_hypotheses for d in diags], cfg, context)
        spectra = dict(diags[0].spectra)
        for d in diags[1:]:
            spectra.update({k: v for k, v in d.spectra.items() if k not in spectra})
        out = replace(diags[0], faults=faults, peaks=[p for d in diags for p in d.peaks],
                      spectra=spectra, notes=[n for d in diags for n in d.notes],
                      evidence=tuple(e for d in diags for e in d.evidence),
                      baseline_deltas=tuple(b for d in diags for b in d.baseline_deltas),
                      confidence_basis=basis)
    if short:
        out = replace(out, faults=[], notes=[*out.notes, short], no_verdict=short)
    elif changed := nonstationary_reason(
            blocks[0].samples, blocks[0].sample_rate_hz, kps[0],
            lines_hz=np.array([f_s, bearing.frequencies(f_s).vc_hz])):
        why = f"nonstationary window (a change of operating state): {changed}; no fault verdict"
        out = replace(out, faults=[], motion=Motion(MotionKind.NONSTATIONARY),
                      notes=[*out.notes, why], no_verdict=why)
    try:
        out = replace(out, levels=overall_levels(blocks, cfg.severity, shaft_hz=f_s))
    except SignalError as exc:  # e.g. a unit without SI factor: levels skipped, said so
        out = replace(out, notes=[*out.notes, str(exc)])
    return out


def _static_shift(statics: Mapping[str, ChannelStatics], baseline: VcBaseline | None,
                  cfg: AnalyzerConfig, bearing: BearingGeometry, shaft_hz: float
                  ) -> StaticShift | None:
    """The journals' sink along the static load (:mod:`~fault_analyzer_node.position`):
    against a displacement baseline of the same machine within the speed tolerance whose
    journal probes read a position, else, with probes measured from the housing centre
    (``cfg.journal_channels``), against the nominal machine's static equilibrium under its
    weight share. Needs the rotor model (the load and its direction, −y); None otherwise."""
    if cfg.rotor is None or cfg.fluid_film or not statics:
        return None
    chans = cfg.journal_channels[1::2] if cfg.journal_channels else LOAD_AXIS_CHANNELS
    if (baseline is not None and baseline.statics
            and baseline.serves(Quantity.DISPLACEMENT, shaft_hz, cfg.baseline_speed_tol)):
        shift = shift_from_baseline(statics, baseline.statics,
                                    nominal_gap_m=bearing.radial_gap_m,
                                    dc_min_ratio=cfg.thresholds.dc_coupled_rms_ratio,
                                    channels=chans)
        if shift is not None:
            return shift
    if cfg.journal_channels:
        r = cfg.rotor
        load = bearing_load_n(disc_mass_kg=r.disc_mass_kg, journal_mass_kg=r.journal_mass_kg,
                              gravity_m_per_s2=r.gravity_m_per_s2, shaft_hz=shaft_hz,
                              eccentricity_m=0.0)
        return shift_from_nominal(statics, bearing=bearing, load_n=load, channels=chans)
    return None


def _baseline_lines(baseline: VcBaseline | None, quantity: Quantity, channel: str,
                    shaft_hz: float, cfg: AnalyzerConfig) -> tuple[tuple[float, float], ...]:
    """The healthy baseline's lines when they describe this record: same quantity, same
    analysis channel, speed within ``cfg.baseline_speed_tol`` (else none)."""
    if (baseline is None or baseline.channel != channel
            or not baseline.serves(quantity, shaft_hz, cfg.baseline_speed_tol)):
        return ()
    return baseline.lines


def _check_turns(duration_s: float, shaft_hz: float) -> None:
    """SignalError when a record is too short for any analysis (< 3 shaft turns)."""
    if duration_s * shaft_hz < 3:
        msg = (f"record of {duration_s:.3g} s holds fewer than 3 shaft turns at "
               f"{shaft_hz:.4g} Hz; give a longer window")
        raise SignalError(msg)


def _bearing_info(bearing: BearingGeometry) -> dict[str, object]:
    """``bearing`` of the JSON contract: preset name, geometry and frequency orders."""
    return {"name": bearing.name, "n_balls": bearing.n_balls,
            "ball_diameter_m": bearing.ball_diameter_m,
            "pitch_diameter_m": bearing.pitch_diameter_m,
            "contact_angle_rad": bearing.contact_angle_rad,
            "orders": {k: round(v, 6) for k, v in bearing.frequencies(1.0).as_dict().items()}}


def _without_verdict(block: VibrationBlock, reason: str, *, shaft_hz: float,
                     bearing: BearingGeometry, channel: str | None,
                     sensor: SensorHealth) -> Diagnosis:
    """Diagnosis of a record unfit for analysis: no spectra, peaks or faults; ``reason``."""
    return Diagnosis(shaft_hz=float(shaft_hz), vc_hz=float(bearing.frequencies(shaft_hz).vc_hz),
                     motion=Motion(MotionKind.UNKNOWN), faults=[], peaks=[],
                     bearing=_bearing_info(bearing), channel=channel or "",
                     window_s=float(block.duration_s), quantity=block.quantity, notes=[reason],
                     sensor=sensor, no_verdict=reason)


@dataclass(frozen=True, slots=True)
class _Window:
    """Stage 0: the validated record and the constants every later stage uses."""

    x: np.ndarray
    fs: float
    duration_s: float
    rms: np.ndarray
    ci: int
    channel: str
    channel_names: tuple[str, ...]
    quantity: Quantity
    shaft_hz: float
    bearing: BearingGeometry


@dataclass(frozen=True, slots=True)
class _Spectra:
    """Stage 1 (spectra): the amplitude spectrum of every channel and the line table."""

    amp: Spectrum
    fmax_hz: float
    floor_width_bins: int
    lines: tuple[Line, ...]


@dataclass(frozen=True, slots=True)
class _Evidence:
    """Stage 3 (evidence): the measurements the rules judge (see ``_evidence``).

    ``distributed`` is the typed evidence of the line rules (None where they do not apply),
    ``combs`` every kinematic family on every channel, ``deltas`` the VC harmonics against
    the healthy baseline; the envelope fields feed the localized-defect rules.
    """

    motion: Motion
    distributed: DistributedEvidence | None
    combs: tuple[CombEvidence, ...]
    deltas: tuple[BaselineDelta, ...]
    vc_levels: dict[str, dict[int, float]]
    envelope_views: dict[str, Spectrum]
    envelope_scores: list[DefectScore]
    envelope_impulsive: Impulsiveness | None
    envelope_baseline_db: Mapping[str, Mapping[str, float]]
    envelope_exclude: tuple[FaultType, ...] = ()
    envelope_on_baseline_channel: tuple[list[DefectScore], Impulsiveness | None] | None = None


def _window(samples: np.ndarray, sample_rate_hz: float, *, channel_names: tuple[str, ...],
            channel: str | None, quantity: Quantity, shaft_hz: float,
            bearing: BearingGeometry) -> _Window:
    """Stage 0: check the samples and pick the analysis channel (largest RMS by default)."""
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != len(channel_names):
        msg = f"samples must be (n_channels={len(channel_names)}, n), got {x.shape}"
        raise SignalError(msg)
    if not np.all(np.isfinite(x)):
        msg = "samples hold NaN/inf; drop or repair the record before analysis"
        raise SignalError(msg)
    fs = float(sample_rate_hz)
    duration = x.shape[1] / fs
    _check_turns(duration, shaft_hz)
    rms = np.std(x, axis=1)
    ci = channel_names.index(channel) if channel is not None else int(np.argmax(rms))
    return _Window(x=x, fs=fs, duration_s=duration, rms=rms, ci=ci, channel=channel_names[ci],
                   channel_names=channel_names, quantity=quantity, shaft_hz=shaft_hz,
                   bearing=bearing)


def _spectra(w: _Window, cfg: AnalyzerConfig) -> _Spectra:
    """Stage 1: Welch amplitude spectra of every channel and the kinematic line table."""
    fr = w.bearing.frequencies(w.shaft_hz)
    nps = min(w.x.shape[1], max(16, round(cfg.window_s * w.fs)))
    amp = amplitude_spectrum(w.x, w.fs, nperseg=nps, overlap=cfg.overlap, window=cfg.window)
    fmax = min(w.fs / 2, max(4 * fr.bpfi_hz, 12 * w.shaft_hz) * 1.5)
    lines = kinematic_lines(w.shaft_hz, w.bearing, fmax_hz=fmax, n_harmonics=cfg.n_harmonics)
    if cfg.fluid_film:
        lines = tuple(ln for ln in lines if ln.family in (Family.SHAFT, Family.SUBHARMONIC)
                      and ln.carrier is None)
    width = max(15, int(2 * w.shaft_hz / amp.resolution) | 1)
    return _Spectra(amp=amp, fmax_hz=fmax, floor_width_bins=width, lines=lines)


#: h3: the fault types of a bearing's races and balls (judged beside an unbalance on the
#: channel their lines hold most of, :func:`_bearing_channel`)
BEARING_FAULTS = frozenset({FaultType.INNER_RACE_WAVINESS, FaultType.OUTER_RACE_WAVINESS,
                            FaultType.BALL_WAVINESS, FaultType.INNER_RACE_DEFECT,
                            FaultType.OUTER_RACE_DEFECT, FaultType.BALL_DEFECT})


def _unbalance_load_ratio(unbalance: UnbalanceEstimate | None, cfg: AnalyzerConfig,
                          shaft_hz: float) -> float | None:
    """The measured unbalance's rotating force per bearing over the static bearing load,
    ``(m_d e ω²/2) / ((m_d/2 + m_b) g)`` (–; None without the rotor or the estimate)."""
    if unbalance is None or cfg.rotor is None:
        return None
    r = cfg.rotor
    static = (r.disc_mass_kg / 2 + r.journal_mass_kg) * r.gravity_m_per_s2
    rotating = r.disc_mass_kg * unbalance.eccentricity_m * (2 * np.pi * shaft_hz) ** 2 / 2
    return rotating / static if static > 0 else None


def _bearing_channel(w: _Window, s: _Spectra, cfg: AnalyzerConfig,
                     unbalance: UnbalanceEstimate | None) -> _Window:
    """h3: beside a measured unbalance (eccentricity at or above ``cfg.unbalance_alarm_m``)
    the channel whose lines a bearing fault holds the largest share of
    (:func:`~fault_analyzer_node.evidence.nonsynchronous_line_share`): the channel of largest
    RMS is then the one of largest 1X, where the unbalance's lines dominate the bearing's.
    Only while the static load exceeds the rotating force (load ratio below
    ``th.static_lift_load_ratio``): beyond it the load zone turns with the shaft and a
    healthy bearing's balls pass it at BPFI, so the lattice ``h·BPFI ± l·f_s`` on that
    channel is the rotating load's, no fault's (3 of 50 simulated unbalance-only runs at load
    ratios 1.7–5 showed it as an inner-race spall of 0.35–0.66). ``w`` unchanged otherwise
    (or when that channel is ``w``'s)."""
    ratio = _unbalance_load_ratio(unbalance, cfg, w.shaft_hz)
    if (cfg.fluid_film or unbalance is None or ratio is None
            or unbalance.eccentricity_m < cfg.unbalance_alarm_m or w.x.shape[0] < 2
            or ratio >= cfg.thresholds.static_lift_load_ratio):
        return w
    share = nonsynchronous_line_share(
        s.amp, w.x.shape[0], shaft_hz=w.shaft_hz,
        vc_hz=w.bearing.frequencies(w.shaft_hz).vc_hz, floor_width_bins=s.floor_width_bins,
        min_snr=cfg.thresholds.min_peak_snr, fmax_hz=s.fmax_hz,
        torus_max_m=cfg.thresholds.torus_max_m, slip=cfg.slip)
    ci = int(np.argmax(share))
    if share[ci] <= share[w.ci]:
        return w
    return replace(w, ci=ci, channel=w.channel_names[ci])


def _peaks(w: _Window, s: _Spectra, cfg: AnalyzerConfig, *, max_peaks: int | None = None
           ) -> list[LabelledPeak]:
    """Stage 2: peaks of the analysis channel above the floor, labelled kinematically (the
    ``max_peaks`` strongest; default ``cfg.max_peaks``)."""
    th = cfg.thresholds
    pk = find_peaks(s.amp, row=w.ci, min_snr=min(th.min_peak_snr, 4.0),
                    floor_width_bins=s.floor_width_bins,
                    max_peaks=cfg.max_peaks if max_peaks is None else max_peaks,
                    fmax=s.fmax_hz)
    matched = match_lines(pk.freq, s.lines, resolution_hz=s.amp.resolution, slip=cfg.slip)
    return [LabelledPeak(float(f), float(a), float(sn), ln.label if ln else "", ln)
            for f, a, sn, ln in zip(pk.freq, pk.amplitude, pk.snr, matched, strict=True)]


def _motion(w: _Window, s: _Spectra, lpeaks: Sequence[LabelledPeak],
            keyphasor_s: np.ndarray | None, cfg: AnalyzerConfig) -> Motion:
    """Poincaré section and motion type: once per turn, or once per VC period when the
    response has no 1X line but a VC line (balanced rotor, docs/model.md §5)."""
    th = cfg.thresholds
    strong = [p for p in lpeaks if p.snr >= th.min_peak_snr]
    has_1x = any(p.is_1x for p in strong)
    vc_line = _vc_lines(strong)
    kinematic_vc = False
    try:
        if not has_1x and vc_line:
            # the kinematic f_vc (from the measured shaft speed) when the VC peak lies within
            # a bin of it: the peak's frequency is quantized to ±½ bin, and a section period
            # off by that drifts through the VC cycle over the window (no return)
            f_vc = vc_line[0].freq_hz
            kin = w.bearing.frequencies(w.shaft_hz).vc_hz
            kinematic_vc = abs(f_vc - kin) <= s.amp.resolution
            sec = poincare_section(w.x, w.fs, period_s=1.0 / (kin if kinematic_vc else f_vc))
        elif keyphasor_s is not None:
            sec = poincare_section(w.x, w.fs, keyphasor_s=keyphasor_s)
        else:
            sec = poincare_section(w.x, w.fs, period_s=1.0 / w.shaft_hz)
        scale = float(np.sqrt(np.sum(w.rms**2)))
        # the line set of the motion: strong lines within the rules' dynamic range of the
        # strongest (the peaks of a noise-free record's numerical floor are no lines)
        a_top = max((p.amplitude for p in strong), default=0.0)
        in_range = [p.freq_hz for p in strong
                    if p.amplitude >= a_top * 10 ** (-th.dynamic_range_db / 20)]
        evidence = line_evidence(w.x[w.ci], w.fs, section_hz=1.0 / sec.period_s,
                                 lines_hz=np.array(in_range),
                                 resolution_hz=s.amp.resolution, motion_fmax_hz=s.fmax_hz,
                                 section_tol_hz=(0.5 * s.amp.resolution if not has_1x
                                                 and vc_line and not kinematic_vc else 0.0),
                                 noise_samples=w.x)
        return section_motion(sec.points, s.amp, scale=scale, row=w.ci,
                              thresholds=cfg.motion,
                              line_freqs_hz=np.array([p.freq_hz for p in strong]),
                              lines=evidence)
    except SignalError:
        return Motion(MotionKind.UNKNOWN)


def _vc_lines(peaks: Sequence[LabelledPeak]) -> list[LabelledPeak]:
    """The peaks on the VC line itself (first VC harmonic)."""
    return [p for p in peaks if p.kind is LineKind.VC_HARMONIC and p.harmonic == 1]


def _distributed_applies(w: _Window, cfg: AnalyzerConfig) -> bool:
    """The line rules run on displacement and velocity (acceleration: with envelope off)."""
    return not cfg.fluid_film and (w.quantity is not Quantity.ACCELERATION
                                   or cfg.envelope is False)


def _envelope_applies(w: _Window, cfg: AnalyzerConfig) -> bool:
    """The envelope (localized-defect) analysis runs on acceleration unless configured."""
    return _envelope_on(w.quantity, cfg)


def _envelope_on(quantity: Quantity, cfg: AnalyzerConfig) -> bool:
    """Whether a record of ``quantity`` gets the envelope analysis under ``cfg``."""
    use = cfg.envelope if cfg.envelope is not None else quantity is Quantity.ACCELERATION
    return bool(use) and not cfg.fluid_film


def _evidence(w: _Window, s: _Spectra, lpeaks: Sequence[LabelledPeak], motion: Motion,
              cfg: AnalyzerConfig, *, baseline: VcBaseline | None,
              journal_excursion: float | None, unbalance: UnbalanceEstimate | None,
              hertz_deflection: float | None,
              keyphasor_s: np.ndarray | None = None,
              static_shift: StaticShift | None = None,
              envelope_in_run: bool | None = None) -> _Evidence:
    """Stage 3: the measurements the rules judge: the peaks attributed to the kinematic
    families, the journal excursion, the healthy baseline's lines, every family on every
    channel, the VC harmonics against the baseline, the squared-envelope views and their
    family scores."""
    th = cfg.thresholds
    fr = w.bearing.frequencies(w.shaft_hz)
    strong = [p for p in lpeaks if p.snr >= th.min_peak_snr]
    vc_line = _vc_lines(strong)
    vc_meas = max(vc_line, key=lambda p: p.amplitude).freq_hz if vc_line else fr.vc_hz
    excursion = journal_excursion
    vc_levels: dict[str, dict[int, float]] = {}
    distributed = None
    combs: tuple[CombEvidence, ...] = ()
    deltas: tuple[BaselineDelta, ...] = ()
    if _distributed_applies(w, cfg):
        if excursion is None and cfg.journal_channels and w.quantity is Quantity.DISPLACEMENT:
            excursion = journal_excursion_m(w.x, w.channel_names, cfg.journal_channels)
        base_lines = _baseline_lines(baseline, w.quantity, w.channel, w.shaft_hz, cfg)
        pe = peak_evidence(lpeaks, shaft_hz=w.shaft_hz, bearing=w.bearing,
                           resolution_hz=s.amp.resolution, slip=cfg.slip, th=th,
                           baseline_lines=base_lines)
        # h5: the comb rules read every line down to the detection limit
        comb_pe = None
        if th.comb_max_peaks > cfg.max_peaks and len(lpeaks) >= cfg.max_peaks:
            comb_pe = peak_evidence(_peaks(w, s, cfg, max_peaks=th.comb_max_peaks),
                                    shaft_hz=w.shaft_hz, bearing=w.bearing,
                                    resolution_hz=s.amp.resolution, slip=cfg.slip, th=th,
                                    baseline_lines=base_lines)
        journal = (JournalEvidence(excursion, w.bearing.radial_gap_m, hertz_deflection)
                   if excursion is not None else None)
        load_ratio = _unbalance_load_ratio(unbalance, cfg, w.shaft_hz)
        distributed = DistributedEvidence(
            peaks=pe, shaft_hz=w.shaft_hz, bearing=w.bearing, motion=motion, journal=journal,
            eccentricity_m=unbalance.eccentricity_m if unbalance is not None else None,
            unbalance_alarm_m=cfg.unbalance_alarm_m, baseline_lines=base_lines,
            unbalance_load_ratio=load_ratio, static=static_shift, comb=comb_pe,
            quantity=w.quantity,
            envelope_in_run=(envelope_in_run if envelope_in_run is not None
                             else _envelope_applies(w, cfg)))
        # h4: the spall lattices on every channel, at the predicted lines
        distributed = replace(distributed, lattices=spall_lattice_evidence(
            s.amp, w.channel_names, w.quantity, shaft_hz=w.shaft_hz, vc_hz=vc_meas,
            bearing=w.bearing, floor_width_bins=s.floor_width_bins, min_snr=th.min_peak_snr,
            dynamic_range_db=th.dynamic_range_db, harmonics=th.spall_lattice_harmonics,
            inner_sidebands=th.inner_spall_max_sideband,
            ball_sidebands=th.ball_spall_max_sideband, torus_max_m=th.torus_max_m))
        # VC harmonics of every channel: compared with a baseline, and a healthy run's
        # make one (outer-race waviness)
        vc_levels = vc_harmonic_levels(
            s.amp, w.channel_names, vc_meas, n_harmonics=cfg.n_harmonics,
            measured=bool(vc_line), slip=cfg.slip, floor_width_bins=s.floor_width_bins,
            min_snr=th.min_peak_snr, dynamic_range_db=th.dynamic_range_db, fmax_hz=s.fmax_hz)
        if baseline is not None and baseline.serves(w.quantity, w.shaft_hz,
                                                    cfg.baseline_speed_tol):
            deltas = baseline_deltas(vc_levels, baseline.levels)
        if w.quantity is Quantity.DISPLACEMENT and cfg.rotor is not None:
            # h5: the journals' VC line against what a gap below the alarm can make
            r = cfg.rotor
            distributed = replace(distributed, vc_modulation=vc_modulation_evidence(
                vc_levels, cfg.journal_channels[1::2] or LOAD_AXIS_CHANNELS,
                bearing=w.bearing, disc_mass_kg=r.disc_mass_kg,
                journal_mass_kg=r.journal_mass_kg,
                shaft_stiffness_n_per_m=r.shaft_stiffness_n_per_m,
                gravity_m_per_s2=r.gravity_m_per_s2,
                eccentricity_m=unbalance.eccentricity_m if unbalance is not None else 0.0,
                shaft_hz=w.shaft_hz, vc_hz=vc_meas, gap_ratio=th.clearance_gap_ratio,
                quasi_static_ratio=th.vc_quasi_static_ratio,
                n_harmonics=min(th.vc_model_harmonics, cfg.n_harmonics)))
    if not cfg.fluid_film:
        combs = comb_evidence(s.amp, w.channel_names, w.quantity, shaft_hz=w.shaft_hz,
                              vc_hz=vc_meas, bearing=w.bearing,
                              floor_width_bins=s.floor_width_bins, min_snr=th.min_peak_snr,
                              fmax_hz=s.fmax_hz, whirl_band_x=th.whirl_band_x,
                              n_harmonics=cfg.n_harmonics)
    views: dict[str, Spectrum] = {}
    scores: list[DefectScore] = []
    impulsive: Impulsiveness | None = None
    base_env: Mapping[str, Mapping[str, float]] = {}
    exclude: tuple[FaultType, ...] = ()
    on_base: tuple[list[DefectScore], Impulsiveness | None] | None = None
    if _envelope_applies(w, cfg):
        base_env = (baseline.envelope_db if baseline is not None
                    and baseline.serves(w.quantity, w.shaft_hz, cfg.baseline_speed_tol)
                    else {})
        views, scores, impulsive = _envelope(w, w.ci, cfg, keyphasor_s)
        # a family's envelope level depends on the transfer path from the bearing to the
        # sensor: the healthy levels serve only the baseline's own channel. A defect's
        # impacts raise the channels near the bearing most (and noise picks one of two
        # symmetric channels), so a faulty run's analysis channel (largest RMS) can differ
        # from the healthy run's: the baseline's channel is then judged against the baseline,
        # and the analysis channel without it, for the families a healthy bearing does not
        # make (BPFO = f_vc is every loaded bearing's: only a baseline tells a spall's)
        if base_env and baseline is not None and baseline.channel not in ("", w.channel):
            if baseline.channel in w.channel_names:
                _, b_scores, b_imp = _envelope(w, w.channel_names.index(baseline.channel),
                                               cfg, keyphasor_s)
                on_base = (b_scores, b_imp)
                exclude = (FaultType.OUTER_RACE_DEFECT,)
            base_env = {}
    return _Evidence(motion=motion, distributed=distributed, combs=combs, deltas=deltas,
                     vc_levels=vc_levels, envelope_views=views, envelope_scores=scores,
                     envelope_impulsive=impulsive, envelope_baseline_db=base_env,
                     envelope_exclude=exclude, envelope_on_baseline_channel=on_base)


def _envelope(w: _Window, row: int, cfg: AnalyzerConfig, keyphasor_s: np.ndarray | None
              ) -> tuple[dict[str, Spectrum], list[DefectScore], Impulsiveness | None]:
    """Squared-envelope views, defect-family scores and impulsiveness of one channel."""
    fr = w.bearing.frequencies(w.shaft_hz)
    impulsive = None
    xe = w.x[row, : int(min(w.x.shape[1], cfg.envelope_max_s * w.fs))]
    if keyphasor_s is not None:
        # the unbalance response is phase-locked to the keyphasor, a bearing's defect
        # rates are not shaft orders: the synchronous part is removed before the
        # envelope and the impulsiveness, so a large 1X cannot hide a bearing fault
        # (fault_analyzer_node/synchronous.py; Randall & Antoni 2011 §3.1)
        xe = remove_synchronous(xe, w.fs, shaft_hz=w.shaft_hz, keyphasor_s=keyphasor_s)
    min_bw = 2.0 * (cfg.n_harmonics + 0.5) * max(fr.bpfi_hz, 2 * fr.bsf_hz)
    if min_bw < w.fs / 2:
        views, kg = envelope_views(xe, w.fs, max_level=cfg.kurtogram_level,
                                   min_bandwidth_hz=min_bw / 2)
        impulsive = measure_impulsiveness(xe, w.fs, quantity=w.quantity, kurtogram=kg)
    else:
        views = {"raw": squared_envelope_spectrum(xe, w.fs),
                 "cpw": squared_envelope_spectrum(xe, w.fs, whiten=True)}
    scores = score_defects(views, shaft_hz=w.shaft_hz, bearing=w.bearing, slip=cfg.slip,
                           n_harmonics=cfg.n_harmonics)
    return views, scores, impulsive


def _rules(w: _Window, lpeaks: Sequence[LabelledPeak], ev: _Evidence, cfg: AnalyzerConfig,
           *, baseline: VcBaseline | None) -> tuple[list[Hypothesis], list[str]]:
    """Stage 4: every rule's hypotheses (unranked, not arbitrated) and the notes on unused
    inputs."""
    th = cfg.thresholds
    hyps: list[Hypothesis] = []
    notes: list[str] = []
    if cfg.fluid_film:
        hyps = classify_fluid_film(lpeaks, shaft_hz=w.shaft_hz, th=th)
    elif ev.distributed is not None:
        hyps = distributed_hypotheses(ev.distributed, th)
        if baseline is not None:
            wavy, note = outer_waviness_hypothesis(
                ev.vc_levels, baseline, shaft_hz=w.shaft_hz, quantity=w.quantity,
                n_balls=w.bearing.n_balls, th=th, speed_tol=cfg.baseline_speed_tol)
            hyps += [wavy] if wavy is not None else []
            notes += [note] if note else []
    if ev.envelope_scores:
        hyps += classify_defects(ev.envelope_scores, th, impulsive=ev.envelope_impulsive,
                                 baseline_db=ev.envelope_baseline_db,
                                 n_balls=w.bearing.n_balls, exclude=ev.envelope_exclude)
        unjudged = (FaultType.OUTER_RACE_DEFECT in ev.envelope_exclude
                    or (w.quantity is not Quantity.ACCELERATION
                        and not ev.envelope_baseline_db))
        if unjudged and not any(h.type is FaultType.OUTER_RACE_DEFECT for h in hyps):
            # h5: the BPFO family no healthy reference judged (classify_defects leaves it out
            # of velocity records without one), scored where impacts are proven
            spall = outer_spall_from_impacts(ev.envelope_scores, ev.envelope_impulsive,
                                             n_balls=w.bearing.n_balls, th=th)
            hyps += [spall] if spall is not None else []
    if ev.envelope_on_baseline_channel is not None and baseline is not None:
        b_scores, b_imp = ev.envelope_on_baseline_channel
        hyps += [replace(h, evidence=f"{baseline.channel} against the healthy baseline: "
                         + h.evidence)
                 for h in classify_defects(b_scores, th, impulsive=b_imp,
                                           baseline_db=baseline.envelope_db,
                                           n_balls=w.bearing.n_balls)]
    return hyps, notes


def _envelope_peaks(w: _Window, s: _Spectra, ev: _Evidence, cfg: AnalyzerConfig
                    ) -> list[dict[str, object]]:
    """Labelled peaks of the raw squared envelope spectrum (for the report; not evidence)."""
    if "raw" not in ev.envelope_views:
        return []
    ses = ev.envelope_views["raw"]
    epk = find_peaks(ses, min_snr=4.0, floor_width_bins=max(15, int(2 * w.shaft_hz
                     / ses.resolution) | 1), max_peaks=cfg.max_peaks, fmax=s.fmax_hz / 1.5)
    elines = kinematic_lines(w.shaft_hz, w.bearing, fmax_hz=s.fmax_hz,
                             n_harmonics=cfg.n_harmonics, vc_label="BPFO")
    elab = label_peaks(epk.freq, elines, resolution_hz=ses.resolution, slip=cfg.slip)
    return [{"freq_hz": float(f), "amplitude": float(a), "label": lab, "snr": float(sn),
             "spectrum": "envelope", "channel": w.channel}
            for f, a, sn, lab in zip(epk.freq, epk.amplitude, epk.snr, elab, strict=True)]


def analyze_samples(
    samples: np.ndarray,
    sample_rate_hz: float,
    *,
    quantity: Quantity,
    channel_names: tuple[str, ...],
    shaft_hz: float,
    bearing: BearingGeometry,
    config: AnalyzerConfig,
    keyphasor_s: np.ndarray | None = None,
    channel: str | None = None,
    baseline: VcBaseline | None = None,
    journal_excursion: float | None = None,
    unbalance: UnbalanceEstimate | None = None,
    hertz_deflection: float | None = None,
    static_shift: StaticShift | None = None,
    envelope_in_run: bool | None = None,
    calibration_context: CalibrationContext | None = None,
) -> Diagnosis:
    """Array-level core of :func:`analyze` (same parameters, samples (channels × n)).

    The stages, in order: :func:`_window` (checks, analysis channel) → :func:`_spectra`
    (amplitude spectra, line table) → :func:`_peaks` (labelled peaks) → :func:`_motion` →
    :func:`_evidence` (journal excursion, baseline lines, VC harmonics, envelope scores) →
    :func:`_rules` (every rule's hypotheses) → :func:`_report` (arbitration, calibrated
    confidence).

    ``journal_excursion`` (m) is the journal excursion measured on the run's displacement
    record (:func:`~fault_analyzer_node.classify.journal_excursion_m`); None = measure it
    here when ``config.journal_channels`` are given and the record is a displacement.
    ``unbalance`` is the disc's eccentricity measured on that record
    (:func:`~fault_analyzer_node.unbalance.estimate_eccentricity`; None = not measured);
    ``hertz_deflection`` (m) the journal's deflection under the known bearing load
    (:func:`~fault_analyzer_node.clearance.hertz_deflection_m`; None = load unknown).
    ``static_shift`` is the journals' sink along the load measured on the run's displacement
    record (:func:`_static_shift`); None = measure it here when the record is a displacement.
    ``envelope_in_run``: some record of the run gets the envelope analysis (None = this
    one does); the line-spectrum ball-spall rule serves only runs without one.
    ``calibration_context``: the run's evidence context for the confidence maps
    (:func:`evidence_context`; None = this record's own: its quantity, ``baseline``
    serving it, the journal channels among ``channel_names``, ``config.rotor``).

    Raises
    ------
    SignalError
        ``samples`` is not (n_channels, n), holds NaN/inf, or spans fewer than 3 shaft turns.
    """
    cfg = config
    w = _window(samples, sample_rate_hz, channel_names=channel_names, channel=channel,
                quantity=quantity, shaft_hz=shaft_hz, bearing=bearing)
    s = _spectra(w, cfg)
    lpeaks = _peaks(w, s, cfg)
    motion = _motion(w, s, lpeaks, keyphasor_s, cfg)
    statics = (channel_statics(w.x, w.channel_names) if quantity is Quantity.DISPLACEMENT
               else {})
    if static_shift is None:
        static_shift = _static_shift(statics, baseline, cfg, bearing, shaft_hz)
    ev = _evidence(w, s, lpeaks, motion, cfg, baseline=baseline,
                   journal_excursion=journal_excursion, unbalance=unbalance,
                   hertz_deflection=hertz_deflection, keyphasor_s=keyphasor_s,
                   static_shift=static_shift, envelope_in_run=envelope_in_run)
    hyps, notes = _rules(w, lpeaks, ev, cfg, baseline=baseline)
    wb = _bearing_channel(w, s, cfg, unbalance) if channel is None else w
    if wb.ci != w.ci:
        # h3: beside a measured unbalance the bearing faults are judged on the channel
        # their lines hold most of, too (the rules do not know each other: per type the
        # arbitration takes the higher score of the two channels)
        lp_b = _peaks(wb, s, cfg)
        ev_b = _evidence(wb, s, lp_b, motion, cfg, baseline=baseline,
                         journal_excursion=journal_excursion, unbalance=unbalance,
                         hertz_deflection=hertz_deflection, keyphasor_s=keyphasor_s,
                         static_shift=static_shift, envelope_in_run=envelope_in_run)
        hyps += [replace(h, evidence=f"{wb.channel} (the channel the bearing's own lines "
                                     f"hold most of beside the unbalance): {h.evidence}")
                 for h in _rules(wb, lp_b, ev_b, cfg, baseline=baseline)[0]
                 if h.type in BEARING_FAULTS]
    if calibration_context is None:
        calibration_context = evidence_context(
            [quantity], cfg, channel_names=channel_names,
            baseline=baseline is not None and baseline.serves(quantity, shaft_hz,
                                                              cfg.baseline_speed_tol))
    faults, basis = _report([hyps], cfg, calibration_context)
    peaks_out: list[dict[str, object]] = [
        {"freq_hz": p.freq_hz, "amplitude": p.amplitude, "label": p.label, "snr": p.snr,
         "spectrum": "amplitude", "channel": w.channel} for p in lpeaks]
    peaks_out += _envelope_peaks(w, s, ev, cfg)
    spectra: dict[str, Spectrum] = {"amplitude": s.amp}
    spectra.update({f"envelope_{k}": v for k, v in ev.envelope_views.items()})
    envelope_db = {sc.view: {t.value: e for t, e in sc.energy_db.items()}
                   for sc in ev.envelope_scores}
    return Diagnosis(shaft_hz=float(shaft_hz), vc_hz=float(bearing.frequencies(shaft_hz).vc_hz),
                     motion=motion, faults=faults, peaks=peaks_out,
                     bearing=_bearing_info(bearing), channel=w.channel,
                     window_s=float(w.duration_s), spectra=spectra, all_hypotheses=hyps,
                     quantity=quantity, vc_levels=ev.vc_levels, notes=notes,
                     unbalance=unbalance, envelope_db=envelope_db, evidence=ev.combs,
                     baseline_deltas=ev.deltas, statics=statics, confidence_basis=basis)
