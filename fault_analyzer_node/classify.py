"""Fault hypotheses from spectral evidence: explainable, physics-based rules.

Two kinds of evidence are scored (rules and their reasons in ``docs/classification.md``):

1. **Localized defects** (acceleration): the energy of the squared envelope spectrum (SES)
   inside the bands of each defect family, relative to the energy of the moving-median floor
   in the same bands (:func:`family_energy_db`). For pure noise the ratio is
   ``E[a²]/median(a)² = 1/ln 2`` (Rayleigh amplitudes), i.e. +1.59 dB; the *excess* over
   that is the evidence. Families (Randall & Antoni 2011 [1]_): outer race ``h·BPFO``;
   inner race ``h·BPFI`` and ``h·BPFI ± 1X`` (load-zone modulation by the shaft); ball
   ``2h·BSF`` and ``2h·BSF ± FTF`` (cage modulation). Bins within two bins of a shaft
   harmonic are excluded (they are not defect evidence). Each SES view (raw, cepstrum
   pre-whitened, kurtogram band — the three methods of the benchmark of Smith &
   Randall [2]_) is scored; a family's confidence is the mean of its per-view confidences,
   so agreement between the views is required for a confident call.
2. **Distributed faults** (displacement/velocity/acceleration amplitude spectra;
   docs/model.md §4.2/§4.4): labelled peaks are grouped into families — unbalance (1X and
   ``qVC ± mX``),
   excessive clearance (subharmonics, 1X dominant over VC, irregular motion), inner-race
   waviness of order N (``|q f_vc − n N f_s|``, n ≠ 0, not explained otherwise), ball
   waviness (``N·BSF ± FTF``, even N), fluid-film whirl (0.35–0.55X, :data:`WHIRL_BAND_X`).
   Outer-race
   waviness (VC harmonics of any channel raised against a healthy baseline) is scored in
   :mod:`~fault_analyzer_node.vc_baseline`.

Confidence of a hypothesis with excess ``x`` (dB) and contrast ``c`` (dB):
``(1 − exp(−x/x0)) (1 − exp(−c/c0))`` with the scales from :class:`ClassifierThresholds`.

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520.
.. [2] W. A. Smith, R. B. Randall, "Rolling element bearing diagnostics using the Case
   Western Reserve University data: A benchmark study", MSSP 64–65 (2015) 100–131.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from fault_analyzer_node.evidence import LineKind, line_kind
from fault_analyzer_node.families import Line
from fault_analyzer_node.impulsive import BROAD_COMB_LINE_DB, Impulsiveness, impacts_shown
from fault_analyzer_node.motion import Motion
from fault_analyzer_node.peaks import floor_prefix_length, noise_floor
from fault_analyzer_node.spectra import Spectrum
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import ParameterError, SignalError
from rotorcm.signals import Quantity
from rotorcm.validation import check_int, check_range

__all__ = [
    "NOISE_EXCESS_DB",
    "WHIRL_BAND_X",
    "ClassifierThresholds",
    "DefectScore",
    "FaultType",
    "Hypothesis",
    "LabelledPeak",
    "classify_defects",
    "classify_distributed",
    "classify_fluid_film",
    "confidence",
    "family_energy_db",
    "impact_certainty",
    "impulsiveness",
    "journal_excursion_m",
    "score_defects",
    "smooth_modulation_sk",
    "thresholds_table",
    "whitened_outer_excess_db",
]

#: band of the fluid-film half-frequency whirl in shaft orders (–): oil and gas films whirl at
#: just under half the shaft speed (0.42–0.49X typical); 0.35 and 0.55 leave room for the
#: film's speed dependence and the spectral resolution (docs/classification.md §2b); the
#: default of ``ClassifierThresholds.whirl_band_x``
WHIRL_BAND_X = (0.35, 0.55)

#: energy of a Rayleigh-distributed noise spectrum over its median floor, 10 log10(1/ln 2) (dB)
NOISE_EXCESS_DB = 10.0 * math.log10(1.0 / math.log(2.0))


class FaultType(Enum):
    """Fault types of the hypotheses (strings of ``FaultHypothesis.fault_type``)."""

    HEALTHY = "healthy"
    UNBALANCE = "unbalance"
    EXCESSIVE_CLEARANCE = "excessive_clearance"
    INNER_RACE_WAVINESS = "inner_race_waviness"
    OUTER_RACE_WAVINESS = "outer_race_waviness"
    BALL_WAVINESS = "ball_waviness"
    INNER_RACE_DEFECT = "inner_race_defect"
    OUTER_RACE_DEFECT = "outer_race_defect"
    BALL_DEFECT = "ball_defect"
    FLUID_FILM_WHIRL = "fluid_film_whirl"


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """One fault hypothesis.

    Attributes
    ----------
    type : FaultType
    confidence : float
        In [0, 1].
    severity : float
        In [0, 1] (0 incipient, 1 severe); scale documented per rule.
    evidence : str
        The peaks / indicators supporting it.
    wave_order : int or None
        Waviness order N where identified.
    measured : bool
        The cause itself was measured (the disc's eccentricity from its force balance, the gap
        from the journals' position), not inferred from lines: arbitration does not let a
        measured unbalance yield to an amplifying fault, and lets an outer-race defect yield
        to a measured clearance.
    score : float or None
        The rule's score when ``confidence`` is its calibrated value
        (:mod:`~fault_analyzer_node.calibration`); None = ``confidence`` is the score.
    vc_share : float
        The share (0–1) of a changed VC response this fault can explain (1 unless measured
        otherwise): the arbitration lets outer-race waviness yield to it in that proportion.
    impacts : float
        Certainty (0–1) that the record shows impacts, which no smooth (distributed) fault
        can make: its spectral kurtosis over the smooth-modulation bound ``2·Nb − 2``
        (:func:`impact_certainty`; localized defects only, 0 otherwise). The arbitration
        lets inner-race and ball waviness yield to it.
    excludes : tuple of FaultType
        Fault types whose lines this hypothesis' line pattern physically rules out (h3: a
        ball comb confined to multiples of N·BSF, N ≥ 4, with 2·BSF empty rules out a ball
        spall, whose pulse train has its fundamental at 2·BSF); the arbitration lets them
        yield to it.
    """

    type: FaultType
    confidence: float
    severity: float
    evidence: str
    wave_order: int | None = None
    measured: bool = False
    score: float | None = None
    vc_share: float = 1.0
    impacts: float = 0.0
    excludes: tuple[FaultType, ...] = ()

    @property
    def rule_score(self) -> float:
        """The rule's score: ``score`` when the confidence is calibrated, else ``confidence``."""
        return self.score if self.score is not None else self.confidence

    def as_dict(self) -> dict[str, object]:
        """JSON form ``{type, confidence, severity, evidence}`` (+ ``wave_order`` if known, +
        ``score``, the rule's score, when the confidence is calibrated)."""
        d: dict[str, object] = {"type": self.type.value, "confidence": round(self.confidence, 3),
                                "severity": round(self.severity, 3), "evidence": self.evidence}
        if self.wave_order is not None:
            d["wave_order"] = self.wave_order
        if self.score is not None:
            d["score"] = round(self.score, 3)
        return d


def _c(value, reason: str):
    """A rule constant: its default and the one-sentence physical reason (field metadata,
    the source of the rules table of docs/classification.md)."""
    return field(default=value, metadata={"reason": reason})


@dataclass(frozen=True, slots=True)
class ClassifierThresholds:
    """Every scale and threshold of the rules, each with its physical reason.

    The reason of each field is in its metadata (``dataclasses.fields(...)[i].metadata
    ["reason"]``) and in the rules table of ``docs/classification.md``
    (:func:`thresholds_table`; a test checks that they agree). Units are in the names
    (``_db``, ``_m``, ``_bins``, ``_x`` shaft orders); the others are dimensionless.
    """

    excess_scale_db: float = _c(
        3.0, "x0 of the confidence law: 3 dB excess (a doubled power) gives 63 % of the "
             "excess factor.")
    contrast_scale_db: float = _c(
        1.5, "c0 of the confidence law: half of x0, a family 1.5 dB over its rival already "
             "wins 63 % of the contrast factor.")
    min_excess_db: float = _c(
        1.0, "An envelope family needs 1 dB over the Rayleigh noise expectation to be "
             "distinguishable from noise at all.")
    report_confidence: float = _c(
        0.2, "Scores below 0.2 are not reported: at that level the evidence is not more "
             "likely than a random line pattern.")
    min_peak_snr: float = _c(
        6.0, "A line needs 6 × (16 dB over) the moving-median floor: Rayleigh noise exceeds "
             "it with probability exp(−36 ln2) ≈ 1e-11 per bin.")
    dominant_ratio: float = _c(
        1.0, "1X dominates VC when it is larger: the dominant line moves from VC to 1X as the "
             "clearance grows (docs/model.md §4.3/§4.4).")
    baseline_rise_db: float = _c(
        6.0, "A line counts as changed against the healthy baseline when it doubled (6 dB), "
             "above the 3.8 dB a 1 % speed change moves it.")
    kurtosis_scale: float = _c(
        1.0, "k0 of the impulsiveness gate: spectral kurtosis 1 (a Gaussian has 0, a sine −1) "
             "gives 63 % of the gate.")
    dynamic_range_db: float = _c(
        60.0, "A sensor's dynamic range: lines 60 dB below the strongest are window leakage "
              "of noise-free simulations, not machine lines.")
    clearance_ratio: float = _c(
        2.0, "Journal excursion over γ0 that means the gap doubled: a nominal bearing lets "
             "the journal reach γ0 plus the Hertz deflection (≈ 1.3 γ0).")
    clearance_gap_ratio: float = _c(
        1.5, "The measured gap (excursion less the Hertz deflection) over γ0 from the normal "
             "to the next ISO 5753-1 clearance group (C3 ≈ 1.6 × CN).")
    energy_fraction_gain: float = _c(
        10.0, "Contrast 10 log10(1 + 10 f) of a family holding the fraction f of the line "
              "energy: 10 % of the energy gives 3 dB, a doubling over nothing.")
    waviness_fraction_gain: float = _c(
        20.0, "The same for a waviness comb, whose lines share the energy with the VC "
              "response that carries them: 5 % of the energy gives 3 dB.")
    db_per_extra_line: float = _c(
        3.0, "Each further member of a comb is an independent observation of the same "
             "pattern: it doubles the evidence (3 dB).")
    irregular_motion_db: float = _c(
        3.0, "Period-k (k ≥ 2) or chaotic motion is a nonlinear sign of a loose bearing "
             "(docs/model.md §4.3), worth a doubling of the clearance contrast.")
    measured_line_tol_bins: float = _c(
        0.5, "Match tolerance of the line sets scaled by a measured VC line: a peak taken at "
             "its bin centre errs by at most half a bin.")
    kinematic_line_tol_bins: float = _c(
        2.0, "Match tolerance without a VC line, plus the slip band: the kinematic cage speed "
             "is only known to a bin or two.")
    min_comb_lines: int = _c(
        2, "A waviness or ball comb needs two lines: one line alone fits some order of "
           "every family.")
    ball_max_order: int = _c(
        20, "Even ball-waviness orders N ≤ 20 are searched: odd orders cancel in the "
            "two-point contact, and N·BSF beyond 20 lies above the analysed band.")
    ball_comb_k: int = _c(
        4, "Cage sidebands |k| ≤ 4 of N·BSF: a single wavy ball orbits with the cage, its "
           "load-zone passage modulates at FTF with a few harmonics.")
    ball_comb_harmonics: int = _c(
        4, "Harmonics m ≤ 4 of 2·BSF in the single-ball comb |m·2BSF + k·FTF|, as the "
           "envelope ball family 2h·BSF, h ≤ 4.")
    torus_max_m: int = _c(
        3, "Beside a 1X line the torus lines |q·f_vc ± m·f_s|, m ≤ 3, are unbalance lines: "
           "the nonlinear contact mixes 1X into every VC harmonic.")
    inner_min_order_with_1x: int = _c(
        4, "Beside a 1X line inner-race orders below 4 are left to the unbalance torus, whose "
           "orders m ≤ 3 it fills.")
    torus_standout_db: float = _c(
        6.0, "An inner-race order must stand 6 dB (a doubling) over the torus orders N ± 1, "
             "beside a 1X line over N ± (torus_max_m + 1), the first orders beyond its own "
             "sidebands ±m·f_s of the rotating load: shaft-synchronous mixing fills "
             "neighbouring orders alike with a smooth decay in m, a race pattern only its own; "
             "the order reported is the most energetic of those standing out.")
    inner_orders_per_ball: int = _c(
        6, "Inner-race orders up to 6·Nb + 2 are searched: the strongest lines of order N, "
           "q·f_vc − N·f_s with q ≈ N/Nb, lie near N·(f_s − f_c), inside the analysed band "
           "6·BPFI = 6·Nb·(f_s − f_c) up to N ≈ 6·Nb.")
    whirl_band_x: tuple[float, float] = _c(
        (0.35, 0.55), "Fluid films whirl just under half the shaft speed (at 42 to 49 %); the "
                      "band leaves room for the speed dependence and the resolution.")
    whirl_alarm_db: float = _c(
        -50.0, "A whirl line more than −50 dB re 1X is a growing film instability, not the "
               "decayed half-frequency whirl of the start transient.")
    yield_to_amplifier: float = _c(
        0.5, "An unbalance inferred from lines yields half the score of a loose bearing or "
             "unstable film: those amplify the 1X response it is judged by.")
    # ---- h5 (issue 15: clearance, unbalance, healthy false alarms, arbitration) ----
    dc_coupled_rms_ratio: float = _c(
        3.0, "A DC-coupled journal probe reads the static sink γ0 + δ (10–30 µm) beside a "
             "vibration RMS of a few µm: a mean within 3 RMS of zero is an AC-coupled probe "
             "and carries no position.")
    static_lift_load_ratio: float = _c(
        1.0, "The journal rests in the bottom of its clearance while the static load exceeds "
             "the unbalance's rotating force; beyond it the journal lifts off and orbits under "
             "the dynamic load, and neither its mean position nor its excursion measures the "
             "gap.")
    # --- h6: inner-race and ball waviness (issue 15) ---
    inner_waviness_harmonics: int = _c(
        2, "Lines |q·f_vc − n·N·f_s| with n ≤ 2 belong to an inner-race order N: the Hertz "
           "contact's δ^1.5 squares the waviness term (docs/model.md §4.2), so a single "
           "Yhland line brings its second harmonic; the n = 1 lines must hold at least half "
           "of the energy, a weak nonlinearity's harmonic being the smaller.")
    ball_cage_harmonics: int = _c(
        3, "Three cage harmonics k·FTF (2k not a multiple of Nb) show one ball unlike the "
           "others: identical balls make the bearing periodic in f_vc = Nb·FTF (and f_vc/2 "
           "when the contact period-doubles), and one line alone fits some member of every "
           "family.")
    # --- h4 (localized vs distributed faults, issue 15) -------------------------------
    impact_certainty_scale: float = _c(
        1.0, "Impacts are certain to 63 % when the spectral kurtosis exceeds the bound "
             "2·Nb − 2 of a smooth modulation (one ball's load lasting at least one ball "
             "pitch of the cage orbit, duty 1/Nb: SK = 2/d − 2) by this many times the bound.")
    spall_comb_max_decay_db: float = _c(
        6.0, "A ball spall's comb falls slowly (a short pulse's harmonics are flat up to π/w "
             "orders of 2·BSF), so 2·BSF stays within 6 dB of its strongest higher comb "
             "order; the higher orders of a smooth N = 2 waviness are nonlinear products "
             "more than 6 dB (half the amplitude) below its 2·BSF.")
    # --- h2 (healthy false alarms: the VC response at BPFO, issue 15) -----------------
    outer_whitened_excess_db: float = _c(
        6.0, "Without a baseline an outer-race envelope comb must survive cepstral "
             "pre-whitening by 6 dB (4 × the floor's energy) over the noise expectation, or "
             "the SK must prove impacts: a healthy bearing's ball passes at f_vc = BPFO are a "
             "discrete line spectrum, which whitening flattens into the noise bins, while a "
             "spall's impacts are broadband and keep their BPFO comb.")
    # --- h3: ball spall against ball waviness (issue 15) -------------------------------
    spall_comb_min_orders: int = _c(
        3, "A ball comb occupying 3 or more even orders of BSF, 2·BSF among them, is a pulse "
           "train when it falls no faster than a pulse train can: a spall's harmonics are "
           "flat up to π/w orders of 2·BSF and at most fall as a step's 1/h beyond, and the "
           "rotor's mass line adds 1/f² in displacement (1/f in velocity), so 2·BSF may "
           "exceed its strongest higher order h·BSF by spall_comb_max_decay_db + 20·(1 + p)·"
           "log10(h/2) dB (p = 2, 1, 0); the m-th order of an N = 2 waviness is an m-th power "
           "product of its amplitude over the Hertz deflection, far weaker (the 1 µm example "
           "bag: 2·BSF 44 dB over 4·BSF).")
    # --- h4: inner-race spalls from the line spectrum (issue 15) -----------------------
    inner_spall_max_sideband: int = _c(
        4, "An inner spall turns with the shaft through the load zone, an arc of ±60–90° of "
           "the fixed ring, whose Fourier orders l ≤ 4 (main lobe and first side lobe) carry "
           "the sidebands h·BPFI ± l·f_s of each BPFI harmonic.")
    inner_spall_min_harmonics: int = _c(
        3, "A spall is a point of the ring holding every wave order, so it fills consecutive "
           "orders N, N + 1 around each multiple k·Nb (the sidebands of k·BPFI); one waviness "
           "order N holds only its multiples nN, an unbalance moving its lines to N ± m only "
           "around N and 2N: consecutive orders around three multiples of Nb are a spall.")
    # --- h5 (issue 15): clearance without a reference, outer-race spall vs waviness -------
    vc_quasi_static_ratio: float = _c(
        0.4, "Below 0.4 × the disc's natural frequency on its shaft the journal follows its "
             "quasi-static equilibrium at f_vc: the dynamic amplification 1/(1 − 0.4²) ≈ 1.2 "
             "(1.5 dB) stays inside the model tolerance.")
    vc_model_tolerance_db: float = _c(
        3.0, "A journal's VC line must exceed the largest one the quasi-static contact law "
             "gives any gap up to the alarm gap by 3 dB (a doubling of power): on 40 simulated "
             "healthy machines below the quasi-static limit the model held the line to +0.6 dB.")
    vc_model_harmonics: int = _c(
        2, "The first two VC harmonics of the journals are compared: the cusp of the load "
           "passing from one ball to two puts the looser bearing's extra modulation into "
           "2·f_vc, and 3·f_vc lies near the disc mode, where the shaft-only amplification "
           "1/(1 − (q f_vc/f_n)²) no longer describes the rotor.")
    vc_model_max_score: float = _c(
        0.6, "A deeper VC modulation is also what an outer-race waviness or a spall under the "
             "load zone makes (BPFO = f_vc), so a clearance judged from it alone is capped "
             "below the 0.7 of a confident call.")
    # --- h4 (issue 15, 2026-12-17 second pass): the spall lattices on every channel -------
    spall_lattice_harmonics: int = _c(
        20, "Harmonics h ≤ 20 of the defect rate (BPFI, 2·BSF) are measured on every channel: a "
            "spall's force steps have a Fourier series falling only as 1/h (a step), so its "
            "20th harmonic lies 26 dB below the first, inside the noise-free range of a journal "
            "probe, while a smooth profile's lines end within a few harmonics.")
    spall_lattice_min_harmonics: int = _c(
        8, "A spall occupies 8 or more harmonics of its defect lattice: twice the 4 that one "
           "waviness order with its Hertz harmonic (n ≤ 2) and the unbalance's sidebands can "
           "touch, or that the machine's own dense lines hit by coincidence.")
    ball_spall_max_sideband: int = _c(
        2, "A spalled ball is modulated by its passage through the load zone once per cage "
           "turn: the zone's first two Fourier orders carry the sidebands 2h·BSF ± k·FTF, "
           "k ≤ 2, of every harmonic of its pulse train.")
    # --- h5 (issue 15): ball spall vs ball waviness, inner-race waviness -----------------
    comb_max_peaks: int = _c(
        400, "The comb rules (ball waviness, ball-spall comb, inner-race waviness) read every "
             "peak above the detection limit, up to 400 (a bound against pathological input "
             "only): a spall's pulse train puts tens of orders of 2·BSF with ±4 cage sidebands "
             "each into the band and an inner-race order its lines q·f_vc ∓ N·f_s for every q, "
             "beside the VC harmonics and the unbalance torus; the 40 strongest kept for "
             "the report are all low orders in displacement, whose receptance rolls off.")

    def __post_init__(self) -> None:
        check_range("excess_scale_db", self.excess_scale_db, 0.0, 100.0, lo_open=True)
        check_range("contrast_scale_db", self.contrast_scale_db, 0.0, 100.0, lo_open=True)
        check_range("min_excess_db", self.min_excess_db, 0.0, 100.0)
        check_range("report_confidence", self.report_confidence, 0.0, 1.0)
        check_range("min_peak_snr", self.min_peak_snr, 1.0, 1e6, lo_open=True)
        check_range("dominant_ratio", self.dominant_ratio, 0.0, 1e6, lo_open=True)
        check_range("baseline_rise_db", self.baseline_rise_db, 0.0, 100.0)
        check_range("kurtosis_scale", self.kurtosis_scale, 0.0, 1e3, lo_open=True)
        check_range("dynamic_range_db", self.dynamic_range_db, 0.0, 400.0, lo_open=True)
        check_range("clearance_ratio", self.clearance_ratio, 1.0, 100.0, lo_open=True)
        check_range("clearance_gap_ratio", self.clearance_gap_ratio, 1.0, 100.0, lo_open=True)
        check_range("energy_fraction_gain", self.energy_fraction_gain, 0.0, 1e3, lo_open=True)
        check_range("waviness_fraction_gain", self.waviness_fraction_gain, 0.0, 1e3,
                    lo_open=True)
        check_range("db_per_extra_line", self.db_per_extra_line, 0.0, 100.0)
        check_range("irregular_motion_db", self.irregular_motion_db, 0.0, 100.0)
        check_range("measured_line_tol_bins", self.measured_line_tol_bins, 0.0, 10.0,
                    lo_open=True)
        check_range("kinematic_line_tol_bins", self.kinematic_line_tol_bins, 0.0, 10.0,
                    lo_open=True)
        for name in ("min_comb_lines", "ball_max_order", "ball_comb_k", "ball_comb_harmonics",
                     "torus_max_m", "inner_min_order_with_1x",
                     "inner_orders_per_ball"):
            check_int(name, getattr(self, name), 1, 1000)
        lo, hi = self.whirl_band_x
        if not 0.0 < lo < hi < 1.0:
            raise ParameterError("whirl_band_x", self.whirl_band_x,
                                 "(lo, hi) shaft orders with 0 < lo < hi < 1")
        check_range("whirl_alarm_db", self.whirl_alarm_db, -200.0, 0.0)
        check_range("yield_to_amplifier", self.yield_to_amplifier, 0.0, 1.0)
        check_range("torus_standout_db", self.torus_standout_db, 0.0, 100.0)
        check_range("dc_coupled_rms_ratio", self.dc_coupled_rms_ratio, 0.0, 1e3)
        check_range("static_lift_load_ratio", self.static_lift_load_ratio, 0.0, 100.0,
                    lo_open=True)
        check_int("inner_waviness_harmonics", self.inner_waviness_harmonics, 1, 10)
        check_int("ball_cage_harmonics", self.ball_cage_harmonics, 1, 100)
        check_range("impact_certainty_scale", self.impact_certainty_scale, 0.0, 1e3,
                    lo_open=True)
        check_range("spall_comb_max_decay_db", self.spall_comb_max_decay_db, 0.0, 100.0)
        check_range("outer_whitened_excess_db", self.outer_whitened_excess_db, 0.0, 100.0)
        check_int("spall_comb_min_orders", self.spall_comb_min_orders, 2, 100)
        check_int("inner_spall_max_sideband", self.inner_spall_max_sideband, 1, 100)
        check_int("inner_spall_min_harmonics", self.inner_spall_min_harmonics, 1, 100)
        check_range("vc_quasi_static_ratio", self.vc_quasi_static_ratio, 0.0, 1.0, lo_open=True)
        check_range("vc_model_tolerance_db", self.vc_model_tolerance_db, 0.0, 100.0)
        check_int("vc_model_harmonics", self.vc_model_harmonics, 1, 8)
        check_range("vc_model_max_score", self.vc_model_max_score, 0.0, 1.0)
        check_int("spall_lattice_harmonics", self.spall_lattice_harmonics, 1, 200)
        check_int("spall_lattice_min_harmonics", self.spall_lattice_min_harmonics, 1, 200)
        check_int("ball_spall_max_sideband", self.ball_spall_max_sideband, 0, 100)
        check_int("comb_max_peaks", self.comb_max_peaks, 1, 100_000)

    def inner_max_order(self, n_balls: int) -> int:
        """Highest inner-race waviness order searched, ``inner_orders_per_ball·Nb + 2``."""
        return self.inner_orders_per_ball * n_balls + 2


def thresholds_table() -> str:
    """The rules table of docs/classification.md: one row per :class:`ClassifierThresholds`
    field, ``| `name` | default | reason |``."""
    import dataclasses

    rows = ["| constant | value | physical reason |", "|---|---|---|"]
    for f in dataclasses.fields(ClassifierThresholds):
        v = f.default
        text = (f"{v[0]:g}–{v[1]:g}" if isinstance(v, tuple) else f"{v:g}")
        rows.append(f"| `{f.name}` | {text} | {f.metadata['reason']} |")
    return "\n".join(rows)


def confidence(excess_db: float, contrast_db: float, th: ClassifierThresholds) -> float:
    """``(1 − e^{−x/x0})(1 − e^{−c/c0})`` for excess x ≥ 0 and contrast c ≥ 0 (dB)."""
    x = max(0.0, excess_db)
    c = max(0.0, contrast_db)
    return (1.0 - math.exp(-x / th.excess_scale_db)) * (1.0 - math.exp(-c / th.contrast_scale_db))


# ---------------------------------------------------------------- localized defects (SES)


@dataclass(frozen=True, slots=True)
class DefectScore:
    """Family energies of one SES view.

    Attributes
    ----------
    view : str
        ``raw``, ``cpw`` or ``kurtogram``.
    energy_db : dict
        FaultType → family energy over floor (dB).
    detail : dict
        FaultType → short text of the strongest family lines (Hz, dB).
    comb_count : dict
        FaultType → number of harmonics of the defect rate (h of ``h·BPFO``, ``h·BPFI`` and
        its sidebands, ``2h·BSF`` and its sidebands) with a line whose band holds
        :data:`~fault_analyzer_node.impulsive.BROAD_COMB_LINE_DB` over the floor.
    """

    view: str
    energy_db: dict[FaultType, float]
    detail: dict[FaultType, str] = field(default_factory=dict)
    comb_count: dict[FaultType, int] = field(default_factory=dict)


def _defect_templates(shaft_hz: float, bearing: BearingGeometry, n_harmonics: int
                      ) -> dict[FaultType, list[tuple[float, float, str]]]:
    """(line frequency, slip-scaled part, label) of each defect family (Hz)."""
    f = bearing.frequencies(shaft_hz)
    nh = n_harmonics
    out: dict[FaultType, list[tuple[float, float, str]]] = {
        FaultType.OUTER_RACE_DEFECT: [(h * f.bpfo_hz, h * f.bpfo_hz, f"{h}BPFO")
                                      for h in range(1, nh + 1)],
        FaultType.INNER_RACE_DEFECT: [],
        FaultType.BALL_DEFECT: [],
    }
    for h in range(1, nh + 1):
        for s, tag in ((-1, "-1X"), (0, ""), (1, "+1X")):
            out[FaultType.INNER_RACE_DEFECT].append(
                (h * f.bpfi_hz + s * shaft_hz, h * f.bpfi_hz, f"{h}BPFI{tag}"))
        # a spalled ball strikes the two races in turn, once each per spin: 2·BSF; the
        # defect rides with the cage, so the lines carry FTF sidebands (Randall & Antoni 2011)
        for s, tag in ((-1, "-FTF"), (0, ""), (1, "+FTF")):
            fb = 2 * h * f.bsf_hz
            out[FaultType.BALL_DEFECT].append((fb + s * f.ftf_hz, fb, f"{2 * h}BSF{tag}"))
        # a spalled ball enters and leaves the load zone once per cage turn: h·FTF
        out[FaultType.BALL_DEFECT].append((h * f.ftf_hz, h * f.ftf_hz, f"{h}FTF"))
    return out


class _ViewSums:
    """Cumulative sums of A² and floor² of one spectrum, shaft-harmonic bins excluded."""

    def __init__(self, spectrum: Spectrum, shaft_hz: float, floor: np.ndarray | None,
                 floor_width_hz: float | None, fmax_hz: float | None = None) -> None:
        amp = np.asarray(spectrum.amplitude, dtype=np.float64).reshape(-1)
        self.res = float(spectrum.resolution)
        self.freq = np.asarray(spectrum.freq, dtype=np.float64)
        if floor is None:
            width = floor_width_hz if floor_width_hz is not None else 2.0 * shaft_hz
            wb = max(3, int(width / self.res))
            if fmax_hz is not None:  # bands end below fmax_hz: floor and sums of a prefix
                n_use = floor_prefix_length(amp.size, int(math.ceil(fmax_hz / self.res)) + 2,
                                            wb)
                amp, self.freq = amp[:n_use], self.freq[:n_use]
            floor = noise_floor(amp, width_bins=wb)
        order = self.freq / shaft_hz
        shaft = np.abs(order - np.round(order)) * shaft_hz <= 2.0 * self.res
        self.a2 = np.where(shaft, 0.0, amp * amp)
        self.f2 = np.where(shaft, 0.0, floor * floor)
        self.ca = np.concatenate(([0.0], np.cumsum(self.a2)))
        self.cf = np.concatenate(([0.0], np.cumsum(self.f2)))
        self.n = amp.size

    def energy(self, lines: Sequence[tuple[float, float, str]], slip: float
               ) -> tuple[float, str]:
        """Family energy over floor (dB) and the text of its 3 strongest lines."""
        if not lines:
            return 0.0, ""
        f0 = np.array([ln[0] for ln in lines])
        f_slip = np.array([ln[1] for ln in lines])
        return self.summary([ln[2] for ln in lines], *self.band_sums(f0, f_slip, slip))

    def band_bins(self, f0: np.ndarray, f_slip: np.ndarray, slip: float
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Bins ``[lo, hi)`` of the band ``f ± (slip·f_slip + 2Δf)`` of each line."""
        tol = slip * f_slip + 2.0 * self.res
        lo = np.clip(np.ceil((f0 - tol) / self.res), 1, self.n).astype(int)
        hi = np.clip(np.floor((f0 + tol) / self.res) + 1, 1, self.n).astype(int)
        return lo, hi

    def band_sums(self, f0: np.ndarray, f_slip: np.ndarray, slip: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Bins ``[lo, hi)`` of the band of each line and its sums of A² and floor²."""
        lo, hi = self.band_bins(f0, f_slip, slip)
        return lo, hi, self.ca[hi] - self.ca[lo], self.cf[hi] - self.cf[lo]

    def covered(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Boolean mask of the bins inside any of the bands ``[lo, hi)``."""
        d = np.zeros(self.n + 1)
        np.add.at(d, lo, 1.0)
        np.add.at(d, hi, -1.0)
        return np.cumsum(d[:-1]) > 0.5

    def sums_without(self, excluded: np.ndarray, lo: np.ndarray, hi: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Band sums of A² and floor² over ``[lo, hi)`` with the ``excluded`` bins left out."""
        keep = ~excluded
        ca = np.concatenate(([0.0], np.cumsum(np.where(keep, self.a2, 0.0))))
        cf = np.concatenate(([0.0], np.cumsum(np.where(keep, self.f2, 0.0))))
        return ca[hi] - ca[lo], cf[hi] - cf[lo]

    def summary(self, labels: Sequence[str], lo: np.ndarray, hi: np.ndarray, e: np.ndarray,
                d: np.ndarray) -> tuple[float, str]:
        """``10 log10(Σ A² / Σ floor²)`` over the bands of one family, and its evidence."""
        if len(labels) == 0:
            return 0.0, ""
        ok = hi > lo
        num, den = float(e[ok].sum()), float(d[ok].sum())
        if den <= 0:
            return 0.0, ""
        good = np.flatnonzero(ok & (d > 0))
        db = 10 * np.log10(np.maximum(e[good], 1e-300) / d[good])
        top = good[np.argsort(db)[::-1][:3]]
        parts = []
        for i in top:
            k = lo[i] + int(np.argmax(self.a2[lo[i]:hi[i]]))
            parts.append(f"{labels[i]} {self.freq[k]:.1f} Hz "
                         f"{10 * math.log10(max(e[i], 1e-300) / d[i]):+.1f} dB")
        return 10.0 * math.log10(max(num, 1e-300) / den), ", ".join(parts)


def family_energy_db(
    spectrum: Spectrum,
    lines: Sequence[tuple[float, float, str]],
    *,
    shaft_hz: float,
    slip: float,
    floor: np.ndarray | None = None,
    floor_width_hz: float | None = None,
) -> tuple[float, str]:
    """Energy of ``spectrum`` in the bands of ``lines`` over the floor energy there (dB).

    Band of a line ``(f, f_slip, label)``: ``f ± (slip·f_slip + 2 Δf)``; bins within
    ``2 Δf`` of a shaft harmonic are excluded. Returns ``(10 log10(Σ A² / Σ floor²), text
    of the 3 strongest lines)``; ``(0, "")`` if no band lies inside the spectrum.
    """
    return _ViewSums(spectrum, shaft_hz, floor, floor_width_hz).energy(lines, slip)


def score_defects(
    views: Mapping[str, Spectrum],
    *,
    shaft_hz: float,
    bearing: BearingGeometry,
    slip: float,
    n_harmonics: int = 4,
) -> list[DefectScore]:
    """Family energies of every SES view (see module docstring)."""
    templates = _defect_templates(shaft_hz, bearing, n_harmonics)
    res = max((v.resolution for v in views.values()), default=0.0)
    fmax = max((f0 + slip * f_slip + 2.0 * res
                for lines in templates.values() for f0, f_slip, _ in lines), default=0.0)
    # all families' lines in one array: one vectorised pass per view, then per-family slices
    all_lines = [ln for lines in templates.values() for ln in lines]
    f0 = np.array([ln[0] for ln in all_lines])
    f_slip = np.array([ln[1] for ln in all_lines])
    labels = [ln[2] for ln in all_lines]
    ends = np.cumsum([len(lines) for lines in templates.values()])
    out = []
    spans = list(zip(templates, np.r_[0, ends[:-1]], ends, strict=True))
    for view, spec in views.items():
        sums = _ViewSums(spec, shaft_hz, None, None, fmax_hz=fmax)
        lo, hi = sums.band_bins(f0, f_slip, slip)
        # bins that two families predict are evidence for neither (they cannot tell them
        # apart): each family is scored on the bins no other family claims
        cover = {ftype: sums.covered(lo[a:b], hi[a:b]) for ftype, a, b in spans}
        energy, detail, comb = {}, {}, {}
        for ftype, a, b in spans:
            shared = np.zeros(sums.n, dtype=bool)
            for other, mask in cover.items():
                if other is not ftype:
                    shared |= mask
            e, d = sums.sums_without(shared, lo[a:b], hi[a:b])
            energy[ftype], detail[ftype] = sums.summary(labels[a:b], lo[a:b], hi[a:b], e, d)
            comb[ftype] = _comb_count(f_slip[a:b], e, d)
        out.append(DefectScore(view=view, energy_db=energy, detail=detail, comb_count=comb))
    return out


def _comb_count(f_slip: np.ndarray, e: np.ndarray, d: np.ndarray) -> int:
    """Number of harmonics ``h = f_slip / f_slip[0]`` with a line (carrier or sideband)
    whose band holds ``BROAD_COMB_LINE_DB`` over the floor; lines below the fundamental (the
    cage harmonics of the ball family) are not harmonics of the defect rate."""
    if f_slip.size == 0 or f_slip[0] <= 0:
        return 0
    h = np.round(f_slip / f_slip[0]).astype(int)
    with np.errstate(divide="ignore", invalid="ignore"):
        db = 10.0 * np.log10(np.where(d > 0, e / np.where(d > 0, d, 1.0), 0.0))
    present = (h >= 1) & (d > 0) & (db >= BROAD_COMB_LINE_DB)
    return int(np.unique(h[present]).size)


def impulsiveness(kurtosis: float, th: ClassifierThresholds) -> float:
    """Impulsiveness factor ``g = 1 − exp(−max(SK, 0)/k0)`` of a spectral kurtosis SK.

    Gaussian noise has SK = 0 and smooth periodic signals SK < 0 (a sine: −1), so g = 0;
    impacts from a localized defect give SK > 0 (Antoni 2006). ``k0 = kurtosis_scale``.
    """
    return 1.0 - math.exp(-max(0.0, kurtosis) / th.kurtosis_scale)


def smooth_modulation_sk(n_balls: int) -> float:
    """Largest spectral kurtosis a smooth (impact-free) modulation of a rolling bearing
    reaches, ``2·Nb − 2`` (–).

    An on/off modulation of duty ``d`` has SK ``2/d − 2`` (Antoni 2006); the shortest smooth
    event of a rolling bearing is one ball's load, which builds and falls over at least one
    ball pitch ``2π/Nb`` of the cage orbit before the next ball takes it over: ``d ≥ 1/Nb``.
    Waviness (whose contacts rectify near the load-zone edges), a healthy bearing's ball
    passages and a loose bearing stay below it (simulated 6305/6306/6205, accelerometer and
    velocity: at most 11 for 7–9 balls); a spall's force steps reach 17–200.
    """
    return 2.0 * n_balls - 2.0


def impact_certainty(spectral_kurtosis: float, n_balls: int, th: ClassifierThresholds
                     ) -> float:
    """Certainty (0–1) that a record of band spectral kurtosis SK shows impacts:
    ``1 − exp(−(SK − b)/(s·b))`` above the smooth bound ``b`` of :func:`smooth_modulation_sk`
    (``s = th.impact_certainty_scale``), 0 at or below it."""
    b = smooth_modulation_sk(n_balls)
    return 1.0 - math.exp(-max(0.0, spectral_kurtosis - b) / (th.impact_certainty_scale * b))


def whitened_outer_excess_db(scores: Sequence[DefectScore]) -> float | None:
    """Excess (dB) of the outer-race family over the noise expectation in the cepstrum
    pre-whitened (``cpw``) SES view; None without that view.

    Pre-whitening ``X/|X|`` gives every bin unit magnitude. The varying-compliance response
    of a healthy loaded bearing is a discrete line spectrum at ``k·f_vc = k·BPFO`` (and its
    torus lines with 1X): a handful of bins among many, so after whitening its share of the
    record, and with it the BPFO comb of the squared envelope, falls to the noise
    expectation (simulated healthy JIS 6306 / 6305 accelerometers: −0.4 to +3.2 dB, while
    their raw views read +40 to +50 dB). A spall's impacts are broadband, every bin of the
    band they excite carries their timing, so their comb survives (CWRU outer-race records
    OR007/OR021: +10.4 to +14.2 dB; a simulated 6305 outer spall +11.8 dB) (Sawalhi &
    Randall 2011; Smith & Randall 2015).
    """
    cpw = next((sc for sc in scores if sc.view == "cpw"), None)
    if cpw is None or FaultType.OUTER_RACE_DEFECT not in cpw.energy_db:
        return None
    return cpw.energy_db[FaultType.OUTER_RACE_DEFECT] - NOISE_EXCESS_DB


def classify_defects(scores: Sequence[DefectScore], th: ClassifierThresholds, *,
                     kurtosis: float | None = None,
                     baseline_db: Mapping[str, Mapping[str, float]] | None = None,
                     impulsive: Impulsiveness | None = None,
                     n_balls: int | None = None,
                     exclude: Sequence[FaultType] = (),
                     ) -> list[Hypothesis]:
    """Hypotheses for localized defects from the SES family energies.

    Rule: in each view v and for each family F, excess ``x = E_F − 1.59 dB`` and contrast
    ``c = E_F − max_{G≠F} E_G`` (negative unless F is the best family of that view). The
    confidence of F is the mean over the views of :func:`confidence` ``(x, c)``, so a family
    that only one view supports gets at most a third of the full confidence and a family
    all views agree on gets all of it. Severity = ``1 − exp(−x_max/20 dB)``. Families with
    ``x_max`` below ``min_excess_db`` are not reported. With ``kurtosis`` (the spectral
    kurtosis of the kurtogram band) the confidence is multiplied by :func:`impulsiveness`:
    a localized defect must produce impacts; periodic but smooth excitation (the VC lines
    of a healthy bearing, which sit at BPFO) gives none. With ``baseline_db`` (``{view:
    {type: dB}}`` of the same machine when healthy) the evidence of a family is its rise
    over the healthy machine's, ``x = E − E_healthy − baseline_rise_db + 3 dB`` as for
    outer-race waviness: a loaded bearing's balls already strike as they enter the load zone,
    at BPFO = f_vc, so a family the healthy machine shows as strongly is no defect.
    ``impulsive`` (:class:`~fault_analyzer_node.impulsive.Impulsiveness` of the record)
    replaces ``kurtosis`` by its spectral kurtosis and adds its indicators to the evidence.
    With ``n_balls`` each hypothesis carries the record's :func:`impact_certainty`
    (``Hypothesis.impacts``): a spectral kurtosis beyond any smooth modulation's proves
    impacts, which the arbitration lets the waviness rules yield to. Families in
    ``exclude`` are not scored.
    """
    if not scores:
        return []
    if impulsive is not None:
        kurtosis = impulsive.spectral_kurtosis
    families = [f for f in scores[0].energy_db if f not in exclude]
    if (impulsive is not None and impulsive.quantity is not Quantity.ACCELERATION
            and not baseline_db):
        # a velocity or displacement record carries the VC lines k·f_vc = k·BPFO of every
        # loaded bearing, impulsive where the balls enter the load zone: there an outer-race
        # spall differs from the healthy response only against a healthy baseline
        families = [f for f in families if f is not FaultType.OUTER_RACE_DEFECT]
    # impacts are proven only by a band a sensor resolves: within its dynamic range of the
    # record's RMS (a noise-free simulation's numerical residue is impulsive too)
    resolved = impulsive is None or impulsive.band_level_db >= -th.dynamic_range_db
    p_imp = (impact_certainty(kurtosis, n_balls, th)
             if kurtosis is not None and n_balls is not None and resolved else 0.0)
    hyps = []
    for ftype in families:
        confs, best = [], (-math.inf, 0.0, "", "")
        for sc in scores:
            e = sc.energy_db[ftype]
            others = [v for k, v in sc.energy_db.items() if k is not ftype]
            contrast = e - max(others) if others else e - NOISE_EXCESS_DB
            excess = e - NOISE_EXCESS_DB
            base = (baseline_db or {}).get(sc.view, {}).get(ftype.value)
            if base is not None:
                excess = min(excess, e - base - th.baseline_rise_db + 3.0)
            confs.append(confidence(excess, contrast, th))
            if excess > best[0]:
                best = (excess, contrast, sc.view, sc.detail.get(ftype, ""))
        excess, contrast, view, text = best
        if excess < th.min_excess_db:
            continue
        conf = float(np.mean(confs))
        support = ", ".join(f"{sc.view} {c:.2f}" for sc, c in zip(scores, confs, strict=True))
        evidence = (f"squared envelope spectrum: family energy {excess:+.1f} dB over noise "
                    f"({view} view, {contrast:+.1f} dB vs the next family); {text}; "
                    f"per-view confidence: {support}")
        if kurtosis is not None:
            g = impulsiveness(kurtosis, th)
            top = max((sc.comb_count.get(ftype, 0) for sc in scores), default=0)
            shown = resolved and impacts_shown(
                kurtosis, top, impulsive.kurtosis if impulsive is not None else None)
            conf *= g if shown else 0.0
            evidence += (f"; {impulsive.text()} (impulsiveness {g:.2f})" if impulsive else
                         f"; spectral kurtosis {kurtosis:.2f} (impulsiveness {g:.2f})")
            evidence += (f"; envelope comb of {top} harmonics" if shown else
                         f"; no impacts shown: the band lies {-impulsive.band_level_db:.0f} dB "
                         "below the record, beyond a sensor's dynamic range"
                         if not resolved and impulsive is not None else
                         f"; no impacts shown: SK ≤ 2 and an envelope comb of {top} "
                         "harmonics (a smooth modulation's squared envelope holds 1× and 2×) "
                         "or a band of discrete lines (kurtosis ≤ 0)")
        if p_imp > 0 and n_balls is not None:
            evidence += (f"; impacts certain to {p_imp:.2f}: SK {kurtosis:.1f} over the "
                         f"{smooth_modulation_sk(n_balls):.0f} a smooth modulation reaches")
        if ftype is FaultType.OUTER_RACE_DEFECT and not any(
                ftype.value in v for v in (baseline_db or {}).values()):
            # h2: no baseline says what this bearing's healthy BPFO = f_vc comb is; only a
            # comb that survives pre-whitening, or impacts beyond any smooth modulation,
            # tell a spall from the VC response
            xw = whitened_outer_excess_db(scores)
            if xw is not None and xw >= th.outer_whitened_excess_db:
                evidence += (f"; the comb survives pre-whitening ({xw:+.1f} dB over noise, "
                             "not the line spectrum of the VC response)")
            else:
                conf *= p_imp
                evidence += ("; no baseline and the comb does not survive pre-whitening ("
                             + (f"{xw:+.1f} dB" if xw is not None else "no cpw view")
                             + f" < {th.outer_whitened_excess_db:g} dB over noise): the VC "
                             f"response at f_vc = BPFO explains it, scaled by the impact "
                             f"certainty {p_imp:.2f}")
        hyps.append(Hypothesis(ftype, conf, 1.0 - math.exp(-excess / 20.0), evidence,
                               impacts=p_imp))
    return sorted(hyps, key=lambda h: h.confidence, reverse=True)


# -------------------------------------------------------- distributed faults (amplitude)


def journal_excursion_m(samples: np.ndarray, channel_names: Sequence[str],
                        journal_channels: Sequence[str], *, quantile: float = 0.99) -> float:
    """Largest distance of the journal centre from the bearing-housing centre (m).

    ``journal_channels`` are pairs ``(x, y)`` of DC-coupled displacement channels measured
    from the housing centre (the simulator's ``journal_l_x, journal_l_y, journal_r_x,
    journal_r_y``; proximity probes with a calibrated centre, i.e. a shaft-centreline
    measurement). Per pair the ``quantile`` of ``sqrt(x² + y²)`` over the record (robust
    to single noisy samples); the largest over the pairs is returned. A journal in a
    bearing with radial gap γ0 reaches at most γ0 plus the Hertz deflection of the loaded
    balls (docs/model.md §1.3), so this measures the clearance directly.

    Raises
    ------
    SignalError
        Odd number of journal channels or a channel missing from the record.
    """
    names = list(channel_names)
    pairs = list(journal_channels)
    if len(pairs) % 2:
        msg = f"journal channels come in (x, y) pairs, got {len(pairs)}: {pairs}"
        raise SignalError(msg)
    missing = [c for c in pairs if c not in names]
    if missing:
        msg = f"journal channel(s) {', '.join(missing)} not in the record ({', '.join(names)})"
        raise SignalError(msg)
    x = np.asarray(samples, dtype=np.float64)
    out = 0.0
    for cx, cy in zip(pairs[::2], pairs[1::2], strict=True):
        r = np.hypot(x[names.index(cx)], x[names.index(cy)])
        out = max(out, float(np.quantile(r, quantile)))
    return out


@dataclass(frozen=True, slots=True)
class LabelledPeak:
    """A peak: frequency (Hz), amplitude (signal unit), SNR (–), label and matched line.

    ``line`` is the kinematic :class:`~fault_analyzer_node.families.Line` the peak matched
    (None = unlabelled); the rules read its family, harmonic and carrier through
    :attr:`kind`, :attr:`harmonic` and :attr:`is_1x`, never the display ``label``.
    """

    freq_hz: float
    amplitude: float
    snr: float
    label: str
    line: Line | None = None

    @property
    def kind(self) -> LineKind:
        """Kinematic kind of the matched line."""
        return line_kind(self.line)

    @property
    def harmonic(self) -> int:
        """Harmonic number of the matched line (0 = unlabelled)."""
        return self.line.harmonic if self.line is not None else 0

    @property
    def is_1x(self) -> bool:
        """The peak is the 1X line."""
        return self.kind is LineKind.SHAFT_HARMONIC and self.harmonic == 1


def classify_distributed(
    peaks: Sequence[LabelledPeak],
    *,
    shaft_hz: float,
    bearing: BearingGeometry,
    resolution_hz: float,
    slip: float,
    motion: Motion,
    th: ClassifierThresholds,
    journal_excursion_m: float | None = None,
    eccentricity_m: float | None = None,
    unbalance_alarm_m: float = 10e-6,
    hertz_deflection_m: float | None = None,
    baseline_lines: Sequence[tuple[float, float]] = (),
) -> list[Hypothesis]:
    """Hypotheses for unbalance, clearance and waviness from labelled peaks (rolling bearings),
    arbitrated among themselves (:func:`~fault_analyzer_node.rules.arbitrate`, nothing
    dropped): the evidence of :func:`~fault_analyzer_node.rules.peak_evidence`, the rules of
    :data:`~fault_analyzer_node.rules.RULES`.

    Parameters
    ----------
    peaks : sequence of LabelledPeak
        Peaks of the amplitude spectrum with their matched kinematic lines
        (:func:`~fault_analyzer_node.families.match_lines`); those below
        ``th.min_peak_snr`` are ignored.
    shaft_hz : float
        Shaft speed (Hz).
    bearing : BearingGeometry
    resolution_hz : float
        Spectral resolution (Hz).
    slip : float
        Allowed relative deviation of bearing frequencies (used without a VC line).
    motion : Motion
        Motion type of the window.
    th : ClassifierThresholds
    journal_excursion_m : float, optional
        Measured journal excursion from the housing centre (m, :func:`journal_excursion_m`).
    eccentricity_m : float, optional
        Mass eccentricity of the disc measured from its force balance (m).
    unbalance_alarm_m : float
        Permissible residual eccentricity (m).
    hertz_deflection_m : float, optional
        Hertz deflection of the journal under the known bearing load (m).
    baseline_lines : sequence of (order, amplitude)
        Lines of the same machine when healthy (shaft orders, amplitudes).

    Returns
    -------
    list of Hypothesis
        Highest score first.
    """
    from fault_analyzer_node.evidence import JournalEvidence
    from fault_analyzer_node.rules import (
        DistributedEvidence,
        arbitrate,
        distributed_hypotheses,
        peak_evidence,
    )

    pe = peak_evidence(peaks, shaft_hz=shaft_hz, bearing=bearing, resolution_hz=resolution_hz,
                       slip=slip, th=th, baseline_lines=baseline_lines)
    journal = (JournalEvidence(journal_excursion_m, bearing.radial_gap_m, hertz_deflection_m)
               if journal_excursion_m is not None else None)
    ev = DistributedEvidence(peaks=pe, shaft_hz=shaft_hz, bearing=bearing, motion=motion,
                             journal=journal, eccentricity_m=eccentricity_m,
                             unbalance_alarm_m=unbalance_alarm_m,
                             baseline_lines=tuple(baseline_lines))
    return arbitrate([distributed_hypotheses(ev, th)], th, keep_all=True)


def classify_fluid_film(peaks: Sequence[LabelledPeak], *, shaft_hz: float,
                        th: ClassifierThresholds, whirl_alarm_db: float | None = None,
                        ) -> list[Hypothesis]:
    """Hypotheses for a rotor in a fluid-film (gas/oil journal) bearing.

    No rolling elements, so no VC or defect families: the 1X line is unbalance; a line at
    0.35–0.55 X (the film's half-frequency whirl, docs/model.md §6.8) standing more than
    ``whirl_alarm_db`` (default ``th.whirl_alarm_db``) above the 1X level is
    ``fluid_film_whirl``; it ranks first through :func:`~fault_analyzer_node.rules.arbitrate`
    (an unstable film is the finding, the unbalance response rides on it). Below the
    stability threshold the whirl of the start transient decays, above it grows, so its
    level relative to 1X (the severity) grows with rotor mass past the threshold.

    Parameters
    ----------
    peaks : sequence of LabelledPeak
        Labelled amplitude-spectrum peaks (labels ``1X``, ``X/2``, ... or empty).
    shaft_hz : float
        Shaft speed (Hz).
    th : ClassifierThresholds
    whirl_alarm_db : float, optional
        Whirl level relative to 1X (dB) from which it is reported (``th.whirl_alarm_db``).

    Returns
    -------
    list of Hypothesis
        Unsorted.
    """
    strong = [p for p in peaks if p.snr >= th.min_peak_snr]
    out: list[Hypothesis] = []
    x1 = [p for p in strong if p.is_1x]
    a1 = max((p.amplitude for p in x1), default=0.0)
    lo, hi = th.whirl_band_x
    whirl = [p for p in strong if lo * shaft_hz <= p.freq_hz <= hi * shaft_hz]
    w = max(whirl, key=lambda p: p.amplitude) if whirl else None
    level_db = 20 * math.log10(w.amplitude / a1) if w is not None and a1 > 0 else (
        0.0 if w is not None else -math.inf)
    alarm = th.whirl_alarm_db if whirl_alarm_db is None else whirl_alarm_db
    if x1:
        p1 = max(x1, key=lambda p: p.amplitude)
        conf = confidence(20 * math.log10(p1.snr / th.min_peak_snr), -level_db, th)
        share = 1.0 / (1 + 10 ** (level_db / 20))
        out.append(Hypothesis(FaultType.UNBALANCE, conf, share,
                              f"1X {p1.freq_hz:.2f} Hz (SNR {20 * math.log10(p1.snr):.0f} dB)"))
    if w is not None and level_db >= alarm:
        conf = confidence(level_db - alarm + 3.0, 20 * math.log10(w.snr / th.min_peak_snr), th)
        out.append(Hypothesis(FaultType.FLUID_FILM_WHIRL, conf,
                              min(1.0, 10 ** (level_db / 20)),
                              f"subsynchronous line {w.freq_hz / shaft_hz:.3f}X "
                              f"{w.freq_hz:.2f} Hz at {level_db:.1f} dB re 1X "
                              f"(alarm {alarm:g} dB)"))
    return out
