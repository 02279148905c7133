"""Rules as data: one rule per fault type over typed evidence, and the one arbitration.

Each rule of :data:`RULES` maps the evidence of a window
(:mod:`~fault_analyzer_node.evidence`) to at most one :class:`~fault_analyzer_node.classify.
Hypothesis`: a *score* in [0, 1] from the confidence law ``(1 − e^{−x/x0})(1 − e^{−c/c0})``
of an excess ``x`` and a contrast ``c`` (dB), a severity and a short evidence text. Every
number a rule uses is a named field of :class:`~fault_analyzer_node.classify.
ClassifierThresholds` with its physical reason; ``docs/classification.md`` holds the same
table (a test checks that they agree).

Rules do not know each other. How hypotheses of different types rank against each other is
decided in one place, :func:`arbitrate`:

1. per type the highest score over the records of the run;
2. a loose bearing (excessive clearance) and an unstable film (whirl) rank before the
   unbalance response they amplify: an unbalance inferred from lines (not measured from the
   disc's force balance) is scaled by ``1 − yield_to_amplifier · c``;
3. impacts tell localized from distributed: inner-race and ball waviness are scaled by
   ``1 − max(c_defect, p_impacts)``: the most confident localized defect's score, or the
   certainty that the record shows impacts at all (``Hypothesis.impacts``: a spectral
   kurtosis beyond the ``2·Nb − 2`` of any smooth modulation); except a ball waviness
   whose lines exclude a spall in every record (``Hypothesis.excludes``: all at multiples
   of N·BSF, N ≥ 4, 2·BSF empty): the ball defect yields ``1 − c_wavy`` to it, and it
   yields only to a race defect's score (a wavy ball that loses contact strikes too);
4. an outer-race defect yields ``1 − c_clearance`` to a *measured* excessive clearance
   (journal position or excursion): a loose bearing's balls strike the outer race as they
   enter the load zone, at f_vc = BPFO; an inner-race waviness yields to it likewise: the
   loose contact's combination lines fill the dense inner-race families by coincidence;
5. outer-race waviness, seen only as VC harmonics changed from the baseline, is the
   explanation of last resort: scaled by ``1 − c_other·s_other`` of the other fault that
   explains most, ``s`` being the share of a VC change that fault can explain (1, except a
   measured unbalance: its rotating force over the static bearing load);
6. scores below ``report_confidence`` are dropped, the rest ranked.

The localized-defect rules (envelope families, impulsiveness) are
:func:`~fault_analyzer_node.classify.classify_defects`; this module calls them unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from fault_analyzer_node.classify import (
    ClassifierThresholds,
    DefectScore,
    FaultType,
    Hypothesis,
    LabelledPeak,
    classify_defects,
    confidence,
    impact_certainty,
    smooth_modulation_sk,
)
from fault_analyzer_node.clearance import VcModulation
from fault_analyzer_node.evidence import (
    JournalEvidence,
    LatticeEvidence,
    LatticeFamily,
    LineKind,
    PeakEvidence,
)
from fault_analyzer_node.families import Family
from fault_analyzer_node.impulsive import Impulsiveness
from fault_analyzer_node.motion import Motion, MotionKind
from fault_analyzer_node.position import StaticShift
from rotorcm.bearings import BearingGeometry
from rotorcm.signals import Quantity

__all__ = [
    "RULES",
    "DistributedEvidence",
    "Rule",
    "arbitrate",
    "distributed_hypotheses",
    "outer_spall_from_impacts",
    "peak_evidence",
]


@dataclass(frozen=True, slots=True)
class DistributedEvidence:
    """What the distributed-fault rules read (one record of a rolling-element bearing).

    Attributes
    ----------
    peaks : PeakEvidence
    shaft_hz : float
    bearing : BearingGeometry
    motion : Motion
    journal : JournalEvidence or None
        The measured journal excursion (None = no journal probes).
    eccentricity_m : float or None
        The disc's mass eccentricity from its force balance (None = not measured).
    unbalance_alarm_m : float
        Permissible residual eccentricity (m).
    baseline_lines : tuple of (order, amplitude)
        The healthy baseline's lines (shaft orders, amplitudes).
    unbalance_load_ratio : float or None
        The measured unbalance's rotating force per bearing over the static bearing load,
        ``(m_d e ω²/2) / ((m_d/2 + m_b) g)`` (–; None = rotor or eccentricity unknown).
    static : StaticShift or None
        The journals' sink along the static load against a healthy baseline or the nominal
        machine (:mod:`~fault_analyzer_node.position`; None = not measured).
    envelope_in_run : bool
        Some record of the run gets the envelope (impact) analysis: localized defects are
        judged there, not from the line spectrum (:func:`rule_ball_spall_comb`).
    vc_modulation : VcModulation or None
        The journals' measured VC line against the largest a gap below the alarm makes
        (:mod:`~fault_analyzer_node.clearance`; None = no displacement record of the journals,
        rotor unknown, or f_vc beyond the quasi-static limit).
    lattices : tuple of LatticeEvidence
        h4: the inner-race and ball spall lattices on every channel of the record
        (:func:`~fault_analyzer_node.evidence.spall_lattice_evidence`; empty = not measured).
    comb : PeakEvidence or None
        h5: the same attribution over every peak down to the detection limit (up to
        ``th.comb_max_peaks``), read by the comb rules of the ball and the inner race
        (:attr:`comb_peaks`); None = the same peaks as ``peaks``.
    quantity : Quantity or None
        h5: the quantity of the record (None = not known): the ball-spall comb is counted in
        velocity or acceleration where the run has them (:func:`rule_ball_spall_comb`).
    """

    peaks: PeakEvidence
    shaft_hz: float
    bearing: BearingGeometry
    motion: Motion
    journal: JournalEvidence | None = None
    eccentricity_m: float | None = None
    unbalance_alarm_m: float = 10e-6
    baseline_lines: tuple[tuple[float, float], ...] = ()
    unbalance_load_ratio: float | None = None
    static: StaticShift | None = None
    envelope_in_run: bool = False
    vc_modulation: VcModulation | None = None
    lattices: tuple[LatticeEvidence, ...] = ()
    comb: PeakEvidence | None = None
    quantity: Quantity | None = None

    @property
    def comb_peaks(self) -> PeakEvidence:
        """h5: the peaks the comb rules read (ball waviness, ball-spall comb, inner-race
        waviness): every line above the detection limit. A spall's pulse train fills tens of
        orders of 2·BSF, each with its cage sidebands, and an inner-race order N its lines
        ``|q·f_vc − N·f_s|`` for every q, far more lines than the strongest few the other
        rules need; in displacement the receptance's roll-off makes the high orders the
        weakest, so a cap on the count cut exactly the orders that tell the comb's breadth."""
        return self.comb if self.comb is not None else self.peaks

    def lifted(self, th: ClassifierThresholds) -> bool:
        """The measured unbalance's rotating force reaches ``th.static_lift_load_ratio`` ×
        the static load: the journal lifts off the bottom of its clearance and orbits under
        the dynamic load (amplified by the rotor's resonances, so not known), and neither its
        mean position nor its excursion measures the gap."""
        lr = self.unbalance_load_ratio
        return lr is not None and lr >= th.static_lift_load_ratio

    def static_gap(self, th: ClassifierThresholds) -> StaticShift | None:
        """The static sink when it measures the gap (None when not measured or
        :meth:`lifted`)."""
        return None if self.static is None or self.lifted(th) else self.static

    @property
    def irregular(self) -> bool:
        """Period-k (k ≥ 2) or chaotic motion: a nonlinear sign of a loose bearing
        (docs/model.md §4.3)."""
        m = self.motion
        return m.kind is MotionKind.CHAOTIC or (m.kind is MotionKind.PERIODIC
                                                and (m.period or 1) >= 2)


# ------------------------------------------------------------------ peak attribution


def _sum2(peaks: Sequence[LabelledPeak]) -> float:
    return float(sum(p.amplitude**2 for p in peaks))


def _fmt(peaks: Sequence[LabelledPeak], n: int = 4,
         name: Callable[[LabelledPeak], str] | None = None) -> str:
    """The ``n`` strongest peaks as ``label f Hz (SNR dB)``; ``name`` names unlabelled ones."""
    top = sorted(peaks, key=lambda p: p.amplitude, reverse=True)[:n]
    return ", ".join(f"{p.label or (name(p) if name else '?')} {p.freq_hz:.2f} Hz "
                     f"(SNR {20 * math.log10(p.snr):.0f} dB)" for p in top)


def _hits(peaks: Sequence[LabelledPeak], freqs: np.ndarray, tol_hz: float
          ) -> list[LabelledPeak]:
    if freqs.size == 0:
        return []
    return [p for p in peaks if np.min(np.abs(freqs - p.freq_hz)) <= tol_hz]


def _in_baseline(peaks: Sequence[LabelledPeak], lines: Sequence[tuple[float, float]],
                 shaft_hz: float, tol_hz: float, rise_db: float) -> list[LabelledPeak]:
    """The peaks a healthy baseline already had: a baseline line (shaft order, amplitude)
    within ``tol_hz`` of the peak's frequency (orders scale with the speed) that the peak
    does not exceed by ``rise_db``."""
    if not lines:
        return []
    f = np.array([o for o, _ in lines]) * shaft_hz
    a = np.array([amp for _, amp in lines])
    out = []
    for p in peaks:
        d = np.abs(f - p.freq_hz)
        i = int(np.argmin(d))
        if d[i] <= tol_hz and p.amplitude <= a[i] * 10 ** (rise_db / 20):
            out.append(p)
    return out


def _subharmonic_hz(p: LabelledPeak, f_vc: float, f_vc_kinematic: float) -> float:
    """Exact frequency of a peak's sub-harmonic line (Hz): a VC sub-harmonic scaled to the
    measured VC frequency ``f_vc``, a shaft sub-harmonic as predicted (the speed is known)."""
    line = p.line
    if line is None:
        return p.freq_hz
    if line.carrier is Family.VC:
        return line.freq_hz / f_vc_kinematic * f_vc
    return line.freq_hz


def _near(p: LabelledPeak, freqs: np.ndarray, tol_hz: float) -> bool:
    """The peak lies within ``tol_hz`` of one of ``freqs`` (Hz)."""
    return freqs.size > 0 and float(np.min(np.abs(freqs - p.freq_hz))) <= tol_hz


def peak_evidence(peaks: Sequence[LabelledPeak], *, shaft_hz: float, bearing: BearingGeometry,
                  resolution_hz: float, slip: float, th: ClassifierThresholds,
                  baseline_lines: Sequence[tuple[float, float]] = (),
                  band_hz: float | None = None) -> PeakEvidence:
    """Attribute the strong peaks of a record to the kinematic families (docs/model.md §4).

    The measured VC line fixes the cage speed: the ball and inner-race line sets are then
    built from it and matched within ``th.measured_line_tol_bins``; without a VC line the
    kinematic values, ``th.kinematic_line_tol_bins`` and the ``slip`` tolerance are used.
    With a measured VC line a peak is a VC harmonic or an unbalance torus line only where it
    lies within that tolerance of ``q·f_vc`` or ``|q·f_vc ± m·f_s|`` (the kinematic labels
    match within the slip band, which at ``8·f_vc`` spans half a shaft order and took the
    strongest line of an order-36 inner race for ``8VC+1X``). ``band_hz`` is the upper end
    of the analysed band (Hz; None = the highest strong peak).
    """
    strong = [p for p in peaks if p.snr >= th.min_peak_snr]
    if not strong:
        return PeakEvidence()
    a_min = max(p.amplitude for p in strong) * 10 ** (-th.dynamic_range_db / 20)
    strong = [p for p in strong if p.amplitude >= a_min]
    fr = bearing.frequencies(shaft_hz)
    one_x = [p for p in strong if p.is_1x]
    a1 = max((p.amplitude for p in one_x), default=0.0)
    snr1 = max((p.snr for p in one_x), default=0.0)
    vc = [p for p in strong if p.kind is LineKind.VC_HARMONIC]
    vc1 = [p for p in vc if p.harmonic == 1]
    avc = max((p.amplitude for p in vc1), default=0.0)
    if vc1:
        scale = max(vc1, key=lambda p: p.amplitude).freq_hz / fr.vc_hz
        tol, slip_tol = th.measured_line_tol_bins * resolution_hz, 0.0
    else:
        scale, tol, slip_tol = 1.0, th.kinematic_line_tol_bins * resolution_hz, slip
    f_vc = fr.vc_hz * scale
    f_top = max(p.freq_hz for p in strong)
    band = max(f_top, band_hz or 0.0)
    torus = [p for p in strong if p.is_1x or p.kind is LineKind.TORUS]
    labelled_sub = [p for p in strong if p.kind is LineKind.SUBHARMONIC]
    # a sub-harmonic is period doubling of the response it divides, so it lies exactly at
    # f_vc/2, 3f_vc/2 of the measured VC line or at n·f_s/2, f_s/3: a peak labelled so
    # within the slip band but off that frequency is another line (e.g. the torus line
    # 4X − VC next to VC/2), no sign of looseness
    subharmonics = [p for p in labelled_sub
                    if abs(p.freq_hz - _subharmonic_hz(p, f_vc, fr.vc_hz))
                    <= tol + slip_tol * p.freq_hz]
    # every VC harmonic and torus order of the band, not only the first four: the VC
    # response and its unbalance mixing reach as far as the contact forces have harmonics
    q_all = np.arange(0, int((f_top + th.torus_max_m * shaft_hz) / f_vc) + 2)
    vc_own = ([p for p in vc if _near(p, q_all[1:] * f_vc, tol)] if vc1 else vc)
    # shaft and VC harmonics are the machine's own lines; a sub-harmonic (X/2, VC/2, 3VC/2,
    # ...) is period doubling of the nonlinear contact, a sign of looseness (docs/model.md
    # §4.3), which a race or ball pattern cannot produce
    explained = [p for p in strong if p.kind is LineKind.SHAFT_HARMONIC or p in vc_own
                 or p in labelled_sub]
    kept = _in_baseline(strong, baseline_lines, shaft_hz, max(tol, resolution_hz),
                        th.baseline_rise_db)
    explained += kept
    if a1 > 0:  # with unbalance, |q f_vc ± m f_s| are unbalance lines [docs/model.md §4.2]
        qq, mm = np.meshgrid(q_all, np.arange(-th.torus_max_m, th.torus_max_m + 1))
        f_unb = np.abs(qq * f_vc + mm * shaft_hz).ravel()
        explained += [p for p in strong if p.is_1x or (p in torus and not vc1)
                      or _near(p, f_unb, tol)]
    return PeakEvidence(
        strong=tuple(strong), total=_sum2(strong), a1x=a1, snr_1x=snr1, a_vc=avc, f_vc=f_vc,
        f_cage=fr.ftf_hz * scale, f_bsf=fr.bsf_hz * scale, tol_hz=tol, slip_tol=slip_tol,
        vc=tuple(vc), subharmonics=tuple(subharmonics),
        torus=tuple(torus), explained=tuple(explained), baseline_kept=len(kept),
        vc_measured=bool(vc1), band_hz=band)


# ------------------------------------------------------------------ the rules


@dataclass(frozen=True, slots=True)
class _OneXOverVc:
    """1X over VC (dB) and its text. A missing VC line is evidence of absence: VC lies below
    the detection limit, so 1X exceeds it by at least the 1X line's excess over that limit."""

    x1_db: float
    ratio_db: float | None
    text: str
    dominance: str

    @classmethod
    def of(cls, pe: PeakEvidence, th: ClassifierThresholds) -> _OneXOverVc:
        x1 = 20 * math.log10(pe.snr_1x / th.min_peak_snr) if pe.a1x > 0 else 0.0
        if pe.a1x > 0 and pe.a_vc > 0:
            r = 20 * math.log10(pe.a1x / pe.a_vc)
            return cls(x1, r, f"1X {r:+.1f} dB re VC",
                       f"1X dominates VC by {r:.1f} dB ({pe.a1x:.3g} vs {pe.a_vc:.3g})")
        if pe.a1x > 0:
            text = f"no VC line above the floor: 1X exceeds its detection limit by ≥ {x1:.1f} dB"
            return cls(x1, x1, text, f"1X dominates VC: {text}")
        return cls(0.0, None, "no 1X line", "")

    def dominant(self, th: ClassifierThresholds) -> bool:
        return self.ratio_db is not None and self.ratio_db > 20 * math.log10(th.dominant_ratio)


def _nonlinear_contrast_db(ev: DistributedEvidence, th: ClassifierThresholds) -> float:
    """Contrast of the nonlinear signs of a loose bearing: sub-harmonic energy fraction and
    irregular motion (docs/model.md §4.3) (dB)."""
    frac_sub = _sum2(ev.peaks.subharmonics) / ev.peaks.total
    return (10 * math.log10(1 + th.energy_fraction_gain * frac_sub)
            + (th.irregular_motion_db if ev.irregular else 0.0))


def _journal_text(j: JournalEvidence, th: ClassifierThresholds) -> tuple[str, float]:
    """Evidence text of the journal excursion and its alarm ratio."""
    g0 = j.nominal_gap_m
    if j.hertz_deflection_m is not None:
        limit = th.clearance_gap_ratio
        return (f"journal excursion {j.excursion_m * 1e6:.1f} µm less the Hertz deflection "
                f"{j.hertz_deflection_m * 1e6:.1f} µm under the bearing load: gap "
                f"{j.gap_m * 1e6:.1f} µm = {j.ratio:.2f} × the nominal {g0 * 1e6:.1f} µm "
                f"(alarm {limit:g} ×)"), limit
    limit = th.clearance_ratio
    return (f"journal excursion {j.excursion_m * 1e6:.1f} µm = {j.ratio:.2f} × the nominal "
            f"gap {g0 * 1e6:.1f} µm (alarm {limit:g} ×)"), limit


def rule_excessive_clearance(ev: DistributedEvidence, th: ClassifierThresholds
                             ) -> Hypothesis | None:
    """Excessive clearance: measured with journal probes (the gap against its alarm), else
    the spectral signature (1X over VC) with the nonlinear signs of a loose bearing."""
    pe = ev.peaks
    r = _OneXOverVc.of(pe, th)
    sub = _fmt(pe.subharmonics) or "none"
    c_extra = _nonlinear_contrast_db(ev, th)
    j = ev.journal
    s = ev.static_gap(th)
    if s is not None:
        # the gap measured as a length: the journals sink along the load by the extra gap;
        # below the alarm the bearing is measured tight and a dominant 1X is unbalance
        limit = th.clearance_gap_ratio
        if s.gap_ratio < limit:
            return None
        conf = confidence(20 * math.log10(s.gap_ratio / limit) + 3.0,
                          20 * math.log10(s.gap_ratio) + c_extra, th)
        jt = f"; {_journal_text(j, th)[0]}" if j is not None and j.nominal_gap_m > 0 else ""
        return Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf,
                          min(1.0, 20 * math.log10(s.gap_ratio) / 20.0),
                          f"{s.text()} (alarm {limit:g} ×){jt}; {r.text}; motion "
                          f"{ev.motion.label}; subharmonics: {sub}", measured=True)
    if j is not None and j.nominal_gap_m > 0 and not ev.lifted(th):
        text, limit = _journal_text(j, th)
        if j.ratio < limit:
            return None
        attributed = (confidence(r.x1_db, r.ratio_db + c_extra, th)
                      if r.dominant(th) and r.ratio_db is not None else 0.0)
        conf = max(attributed, confidence(20 * math.log10(j.ratio / limit) + 3.0,
                                          20 * math.log10(j.ratio) + c_extra, th))
        return Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf,
                          min(1.0, 20 * math.log10(j.ratio) / 20.0),
                          f"{text}; {r.text}; motion {ev.motion.label}; subharmonics: {sub}",
                          measured=True)
    by_vc = _clearance_from_vc_modulation(ev, th, c_extra)
    if pe.a1x <= 0 or not r.dominant(th) or r.ratio_db is None:
        return by_vc
    conf = confidence(r.x1_db, c_extra, th)
    if conf <= 0:
        return by_vc
    frac_sub = _sum2(pe.subharmonics) / pe.total
    by_1x = Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf, min(1.0, r.ratio_db / 20.0 + frac_sub),
                       f"{r.dominance}; motion {ev.motion.label}; subharmonics: {sub}")
    return by_1x if by_vc is None or by_1x.confidence >= by_vc.confidence else by_vc


def _clearance_from_vc_modulation(ev: DistributedEvidence, th: ClassifierThresholds,
                                  c_extra: float) -> Hypothesis | None:
    """Excessive clearance from the journals' VC line, without a reference (h5).

    A larger gap against the Hertz deflection leaves fewer balls in the load zone, so the
    journal's sink is modulated more deeply as the balls roll through it
    (:func:`~fault_analyzer_node.clearance.vc_line_m`). Below the quasi-static limit the
    measured line is compared with the largest one the contact law gives *any* gap up to the
    alarm gap under the static load and the unbalance force (``ev.vc_modulation``): beyond it
    by ``th.vc_model_tolerance_db`` the gap is larger than the alarm. The score is capped at
    ``th.vc_model_max_score``: an outer-race waviness or spall under the load zone deepens the
    VC modulation too. Not used where the journal lifts off
    (:meth:`DistributedEvidence.lifted`): the load is then not static.
    """
    vm = ev.vc_modulation
    if vm is None or ev.lifted(th):
        return None
    x = vm.ratio_db - th.vc_model_tolerance_db
    conf = min(th.vc_model_max_score, confidence(x, x + c_extra, th))
    if conf <= 0:
        return None
    return Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf, min(1.0, vm.ratio_db / 20.0),
                      f"{vm.text()}: fewer balls carry the load than any gap below the alarm "
                      f"allows (model tolerance {th.vc_model_tolerance_db:g} dB; score at most "
                      f"{th.vc_model_max_score:g}: an outer-race fault modulates VC too); motion "
                      f"{ev.motion.label}; subharmonics: {_fmt(ev.peaks.subharmonics) or 'none'}")


def rule_unbalance(ev: DistributedEvidence, th: ClassifierThresholds) -> Hypothesis | None:
    """Unbalance: the 1X line and the torus lines ``qVC ± mX``; with the rotor known, the
    measured eccentricity against its alarm."""
    pe = ev.peaks
    if pe.a1x <= 0:
        return None
    r = _OneXOverVc.of(pe, th)
    frac = _sum2(pe.torus) / pe.total
    c_lines = 10 * math.log10(1 + th.energy_fraction_gain * frac)
    text = (f"1X line and unbalance sidebands qVC±mX hold {100 * frac:.0f} % "
            f"of the line energy: {_fmt(pe.torus)}")
    conf = confidence(r.x1_db, c_lines, th)
    measured = ev.eccentricity_m is not None
    if ev.eccentricity_m is not None:  # the force balance measures the cause itself
        e = ev.eccentricity_m
        g = e * 2 * math.pi * ev.shaft_hz * 1e3
        # h3: the forward 1X force on the disc is the unbalance's alone (no bearing fault
        # makes one), so the measurement's margin over the alarm is its contrast too; the
        # share of the line energy only rivals it from the lines, and a bearing fault beside
        # the unbalance takes that share with lines of its own (an outer-race waviness at
        # 700 rpm held the line energy beside a measured 13 µm: unbalance 0.08, unreported)
        margin = 20 * math.log10(e / ev.unbalance_alarm_m) if e > 0 else -math.inf
        conf = (confidence(margin + 3.0, max(c_lines, margin), th)
                if e >= ev.unbalance_alarm_m else 0.0)
        text = (f"disc eccentricity {e * 1e6:.1f} µm (G {g:.2g} at {60 * ev.shaft_hz:.0f} rpm)"
                f" from its force balance, alarm {ev.unbalance_alarm_m * 1e6:.1f} µm; " + text)
    elif ev.journal is not None and ev.journal.nominal_gap_m > 0:
        jt, limit = _journal_text(ev.journal, th)
        if ev.journal.ratio < limit:
            text += f"; {jt}: nominal gap, the 1X level is unbalance response"
    if conf <= 0:  # below the alarm a measured eccentricity is a tolerated residual
        return None
    # the VC response comes from the balls rolling through the load zone: an unbalance
    # changes it only as far as its rotating force moves that zone, i.e. in proportion to
    # its force over the static bearing load (a 122 µm unbalance at 1759 rpm, 0.34 of the
    # load, raised no VC harmonic by 6 dB over its healthy twin)
    share = (min(1.0, ev.unbalance_load_ratio) if measured and ev.unbalance_load_ratio
             is not None else 1.0)
    return Hypothesis(FaultType.UNBALANCE, conf, pe.a1x / (pe.a1x + pe.a_vc), text,
                      measured=measured, vc_share=share)


def _comb_members(peaks: Sequence[LabelledPeak], base_hz: float, spacing_hz: float,
                  ks: np.ndarray, tol_hz: float) -> set[int]:
    """The k of the comb lines ``base + k·spacing`` that a peak matches within ``tol_hz``."""
    out = set()
    for p in peaks:
        d = np.abs(base_hz + ks * spacing_hz - p.freq_hz)
        if d.min() <= tol_hz:
            out.add(int(ks[int(np.argmin(d))]))
    return out


def _inner_family(f_vc: float, shaft_hz: float, order: int, top_hz: float, harmonics: int = 1
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The lines of an inner-race waviness of order N up to ``top_hz``: ``|q·f_vc − n·N·f_s|``
    and ``q·f_vc + n·N·f_s`` for every q ≥ 1 and n = 1…``harmonics`` (Hz, > 0), and the q of
    each (docs/model.md §4.2).

    The profile ``cos N(θ_j − ωt)`` of ball j, weighted by the load zone's Fourier orders l
    and summed over the Nb equally spaced balls, survives where ``q·Nb = N ± l``: every q
    has a line, the strongest near ``q = N/Nb`` (l small; l = ±1 the Yhland lines ``q·BPFI ±
    f_s``), so an order N ≈ 5·Nb has its lines at q ≈ 5, not among the first four.
    """
    fs, qs = [], []
    for n in range(1, harmonics + 1):
        m = n * order * shaft_hz
        q = np.arange(1, int((m + top_hz) / f_vc) + 2)
        fs += [np.abs(q * f_vc - m), q * f_vc + m]
        qs += [q, q]
    f, qq = np.concatenate(fs), np.concatenate(qs)
    keep = (f > 0) & (f <= top_hz)
    return f[keep], qq[keep]


def _hits_within(peaks: Sequence[LabelledPeak], freqs: np.ndarray, tol_hz: np.ndarray
                 ) -> list[LabelledPeak]:
    """The peaks within the per-line tolerance ``tol_hz`` of one of ``freqs`` (Hz)."""
    if freqs.size == 0:
        return []
    return [p for p in peaks if float(np.min(np.abs(freqs - p.freq_hz) - tol_hz)) <= 0.0]


@dataclass(frozen=True, slots=True)
class _InnerLines:
    """The inner-race families searched on a record: orders ``n_min…n_max``, their lines up
    to the highest strong peak and the tolerance of each line (Hz)."""

    n_min: int
    n_max: int
    top_hz: float
    harmonics: int
    every: np.ndarray  # the lines of all searched orders (Hz), for the nearest-family test

    @classmethod
    def of(cls, ev: DistributedEvidence, th: ClassifierThresholds) -> _InnerLines:
        pe = ev.comb_peaks
        n_min = th.inner_min_order_with_1x if pe.a1x > 0 else 2
        n_max = th.inner_max_order(ev.bearing.n_balls)
        top = max((p.freq_hz for p in pe.strong), default=0.0) + pe.tol_hz
        every: list[np.ndarray] = []
        if top > 0 and pe.f_vc > 0:  # _inner_family of every order at once
            for n in range(1, th.inner_waviness_harmonics + 1):
                m = n * np.arange(n_min, n_max + 1)[:, None] * ev.shaft_hz
                q = np.arange(1, int((n * n_max * ev.shaft_hz + top) / pe.f_vc) + 2)[None, :]
                f = np.concatenate([np.abs(q * pe.f_vc - m).ravel(), (q * pe.f_vc + m).ravel()])
                every.append(f[(f > 0) & (f <= top)])
        return cls(n_min, n_max, top, th.inner_waviness_harmonics,
                   np.concatenate(every) if every else np.zeros(0))

    def family(self, pe: PeakEvidence, shaft_hz: float, order: int,
               harmonics: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Lines of ``order`` and their tolerances: ``tol_hz`` plus the slip band of the
        ``q·f_vc`` part when no VC line fixed the cage speed (Hz)."""
        f, q = _inner_family(pe.f_vc, shaft_hz, order, self.top_hz,
                             self.harmonics if harmonics is None else harmonics)
        return f, pe.tol_hz + pe.slip_tol * q * pe.f_vc


@dataclass(frozen=True, slots=True)
class _BallCombs:
    """The cage-modulated combs ``N·BSF + k·FTF`` (even N) among the unexplained peaks.

    ``orders`` are the even orders whose comb shows cage modulation (:meth:`of`),
    ``energy`` the Σ A² of the unexplained comb lines of every even order with at least one
    (``touched``: the orders a line pattern occupies at all)."""

    best: tuple[float, int, tuple[LabelledPeak, ...], str]
    any_hit: tuple[LabelledPeak, ...]
    orders: tuple[int, ...]
    energy: tuple[tuple[int, float], ...] = ()

    @property
    def touched(self) -> tuple[int, ...]:
        """Even orders with at least one unexplained comb line."""
        return tuple(n for n, _ in self.energy)

    def order_energy(self, nw: int) -> float:
        """Σ A² of the unexplained lines of the comb of order ``nw`` (0 when empty)."""
        return dict(self.energy).get(nw, 0.0)

    def confined(self, nw: int) -> bool:
        """h3: every occupied order is a multiple of ``nw`` ≥ 4 (so 2·BSF is empty): the
        pattern of one wavy ball of order N = ``nw``, whose contact is periodic in π/N of
        its spin and so has lines at multiples of N·BSF only; a spall's pulse train, of
        period π (one hit on each race per spin), has its fundamental at 2·BSF."""
        return nw >= 4 and bool(self.energy) and all(n % nw == 0 for n in self.touched)

    @classmethod
    def of(cls, ev: DistributedEvidence, th: ClassifierThresholds) -> _BallCombs:
        pe = ev.comb_peaks
        ks = np.arange(-th.ball_comb_k, th.ball_comb_k + 1)
        best: tuple[float, int, tuple[LabelledPeak, ...], str] = (0.0, 0, (), "")
        any_hit: list[LabelledPeak] = []
        orders: list[int] = []
        energy: list[tuple[int, float]] = []
        # nearest family wins, as for the inner race: a line nearer to a line of an
        # inner-race order than to its comb member is no ball evidence (an order-16 inner
        # race on 8 balls put its strongest line, 2·BPFI, half a bin from 4·BSF + 4·FTF)
        inner = _InnerLines.of(ev, th).every
        for nw in range(2, th.ball_max_order + 1, 2):
            f = nw * pe.f_bsf + ks * pe.f_cage
            f = f[f > 0]
            t = pe.tol_hz + pe.slip_tol * nw * pe.f_bsf
            hit = [p for p in _hits(pe.strong, f, t) if p not in pe.explained
                   and not (inner.size and np.min(np.abs(inner - p.freq_hz))
                            < np.min(np.abs(f - p.freq_hz)))]
            any_hit += hit
            if hit:
                energy.append((nw, _sum2(hit)))
            # cage modulation must show: the Yhland pair N·BSF ± FTF (docs/model.md §4.1), or
            # three comb members at consecutive k (spacing exactly f_c; VC, shaft and
            # inner-race combinations are spaced by f_vc = Nb·f_c, f_s or N·f_s)
            k_hit = _comb_members(hit, nw * pe.f_bsf, pe.f_cage, ks, t)
            why = ("N·BSF ± FTF pair" if {-1, 1} & k_hit else
                   "three lines spaced by FTF" if any({k, k + 1, k + 2} <= k_hit for k in ks)
                   else "")
            if len(hit) >= th.min_comb_lines and why:
                orders.append(nw)
                if _sum2(hit) > best[0]:
                    best = (_sum2(hit), nw, tuple(hit), why)
        return cls(best, tuple(any_hit), tuple(orders), tuple(energy))

    @property
    def broad(self) -> bool:
        """h3: cage-modulated combs at two or more even orders with no common divisor
        beyond 2 (4 and 6·BSF, or 2 and 4·BSF), 2·BSF among the occupied orders: no single
        wavy ball of order N ≥ 4 makes them (its lines lie at multiples of N·BSF), a
        spall's pulse train or an N = 2 waviness does."""
        return (len(self.orders) >= 2 and math.gcd(*self.orders) == 2
                and 2 in self.touched)


def _kept_text(pe: PeakEvidence) -> str:
    return (f"; {pe.baseline_kept} lines already in the healthy baseline left out"
            if pe.baseline_kept else "")


def _one_ball_lines(ev: DistributedEvidence, th: ClassifierThresholds
                    ) -> tuple[list[LabelledPeak], set[int]]:
    """The lines of one ball unlike the others among the unexplained peaks: the cage
    harmonics ``k·f_c`` with 2k not a multiple of Nb and, beside a 1X line, their unbalance
    sidebands ``|k·f_c ± m·f_s|`` (m ≤ ``torus_max_m``); and the k of the cage harmonics.

    Identical balls make the bearing periodic in ``f_vc = Nb·f_c`` (race patterns, spalls
    and the unbalance torus add only combinations of f_vc and f_s); one ball that differs
    (a wavy ball, whose Hertz contact δ^1.5 rectifies its profile into a mean offset that
    orbits with the cage; a spalled ball; a cage fault) repeats with the cage, at k·f_c.
    """
    pe = ev.comb_peaks
    if pe.f_cage <= 0 or not pe.strong:
        return [], set()
    top = max(p.freq_hz for p in pe.strong) + pe.tol_hz
    k = np.arange(1, int(top / pe.f_cage) + 2)
    # multiples of f_vc/2 are the period-doubled VC response (VC/2, 3VC/2, ...: a
    # loose contact's sub-harmonics, docs/model.md §4.3), not a ball
    k = k[(2 * k) % ev.bearing.n_balls != 0]
    f0 = k * pe.f_cage
    fams = [(f0, k, True)]
    if pe.a1x > 0:
        fams += [(np.abs(f0 + s * m * ev.shaft_hz), k, False)
                 for m in range(1, th.torus_max_m + 1) for s in (-1, 1)]
    inner = _InnerLines.of(ev, th).every
    hits: list[LabelledPeak] = []
    ks: set[int] = set()
    for p in pe.strong:
        if p in pe.explained:
            continue
        for f, kk, pure in fams:
            d = np.abs(f - p.freq_hz) - (pe.tol_hz + pe.slip_tol * kk * pe.f_cage)
            i = int(np.argmin(d))
            near_inner = inner.size and np.min(np.abs(inner - p.freq_hz)) < abs(
                f[i] - p.freq_hz)
            if d[i] <= 0 and not near_inner:
                hits.append(p)
                if pure:
                    ks.add(int(kk[i]))
                break
    return hits, ks


def rule_ball_waviness(ev: DistributedEvidence, th: ClassifierThresholds) -> Hypothesis | None:
    """Ball waviness: a cage-modulated comb ``N·BSF + k·FTF`` of an even order N, and the
    cage harmonics of one ball unlike the others (:func:`_one_ball_lines`).

    h3: one wavy ball of order N makes its contact periodic in π/N of its spin, so its lines
    lie at multiples of N·BSF only. Combs at orders without a common divisor beyond 2
    (:attr:`_BallCombs.broad`) refute every N ≥ 4: the wave order is then 2, the one
    waviness that shares the spall's comb (:func:`rule_ball_spall_comb` tells them
    apart). A comb confined to multiples of N ≥ 4 with 2·BSF empty
    (:meth:`_BallCombs.confined`) rules out a ball spall, whose pulse train has its
    fundamental at 2·BSF (``Hypothesis.excludes``; the arbitration lets the spall yield).
    """
    pe = ev.comb_peaks
    combs = _BallCombs.of(ev, th)
    _, nw, hit, why = combs.best
    cage, ks = _one_ball_lines(ev, th)
    cage = cage if len(ks) >= th.ball_cage_harmonics else []
    lines = list(hit) + [p for p in cage if p not in hit]
    if not lines:
        return None
    frac = _sum2(lines) / pe.total
    n = len(lines)
    conf = confidence(10 * math.log10(1 + th.waviness_fraction_gain * frac)
                      + th.db_per_extra_line * (n - 1), th.db_per_extra_line * (n - 1), th)
    text = (f"lines N·BSF ± k·FTF of ball wave order N = {nw} ({why}): {_fmt(hit)}; "
            f"orders with a comb: {', '.join(map(str, combs.orders))}" if hit else
            "no comb N·BSF ± k·FTF")
    excludes: tuple[FaultType, ...] = ()
    if hit and combs.broad and nw != 2:
        text += (f"; combs at orders {', '.join(map(str, combs.orders))} share no divisor "
                 f"beyond 2: no wave order N ≥ 4 makes them (its lines lie at multiples of "
                 f"N·BSF), so N = 2, the waviness that shares a spall's comb")
        nw = 2
    elif hit and (g := math.gcd(*combs.touched)) >= 4 and combs.confined(g):
        # the occupied orders' common divisor is the wave order (its harmonics are the
        # contact's nonlinear products, which the rotor's response may raise above it)
        excludes = (FaultType.BALL_DEFECT,)
        text += (f"; every ball line lies at a multiple of {g}·BSF (orders "
                 f"{', '.join(map(str, combs.touched))}): wave order N = {g}, and 2·BSF is "
                 f"empty: no ball spall, whose pulse train has its fundamental at 2·BSF")
        nw = g
    if cage:
        text += (f"; one ball unlike the others: cage harmonics k·FTF at k = "
                 f"{', '.join(map(str, sorted(ks)))} (not multiples of Nb = "
                 f"{ev.bearing.n_balls}): {_fmt(cage, name=lambda p: 'k·FTF±mX')}")
    return Hypothesis(FaultType.BALL_WAVINESS, conf, min(1.0, 2 * frac), text + _kept_text(pe),
                      wave_order=nw or None, excludes=excludes)


def rule_ball_spall_comb(ev: DistributedEvidence, th: ClassifierThresholds
                         ) -> Hypothesis | None:
    """Ball spall from the line spectrum: the more confident of the cage-modulated comb
    among the analysis channel's strong peaks (:func:`_ball_spall_from_peaks`, h4/h3; runs
    without an envelope analysis only) and the comb's breadth on every channel
    (:func:`rule_ball_spall_lattice`, h4; every displacement and velocity record)."""
    return _more_confident(_ball_spall_from_peaks(ev, th), rule_ball_spall_lattice(ev, th))


def _more_confident(*hs: Hypothesis | None) -> Hypothesis | None:
    """The hypothesis of highest score among ``hs`` (None when all are None)."""
    return max((h for h in hs if h is not None), key=lambda h: h.confidence, default=None)


def _pulse_train_decay_db(quantity: Quantity | None, order: int,
                          th: ClassifierThresholds) -> float:
    """Largest level of 2·BSF over the comb order ``order``·BSF a ball spall's pulse train
    can show (dB): ``spall_comb_max_decay_db + 20·(1 + p)·log10(order/2)``, a step's 1/h
    times the mass line's 1/f^p of the measured quantity (p = 2 displacement or unknown,
    1 velocity, 0 acceleration)."""
    p = 1 if quantity is Quantity.VELOCITY else 0 if quantity is Quantity.ACCELERATION else 2
    return th.spall_comb_max_decay_db + 20.0 * (1 + p) * math.log10(order / 2.0)


def _ball_spall_from_peaks(ev: DistributedEvidence, th: ClassifierThresholds
                           ) -> Hypothesis | None:
    """Ball spall from the line spectrum (h4, h3): a broad cage-modulated comb over even
    orders of BSF that no single wave order N ≥ 4 makes, whose 2·BSF does not dominate.

    A spalled ball meets either race once per spin, a loss of deflection over its width w
    (docs/model.md §1.6): a pulse train at 2·BSF whose harmonics reach ~π/w orders of
    2·BSF with slowly falling levels, each carrying the cage sidebands of the ball's orbit.
    A waviness of even order N puts its comb at multiples of N·BSF alone (N ≥ 4: 2·BSF
    stays empty) or, for N = 2, at 2·BSF with nonlinear harmonics well below it. So the
    comb must be :attr:`_BallCombs.broad` (cage-modulated combs at ≥ 2 even orders whose
    greatest common divisor is 2, a line at 2·BSF), and 2·BSF must not exceed the strongest
    higher comb order by more than ``spall_comb_max_decay_db`` (the rotor's transfer
    function may raise the higher orders near a resonance, never a smooth wave's weak
    harmonics to its fundamental's level); or the comb occupies
    ``spall_comb_min_orders`` even orders or more, a cage-modulated 2·BSF among them, with
    no common divisor beyond 2, falling no faster than a pulse train seen through the
    rotor's mass line (:func:`_pulse_train_decay_db`: displacement falls as 1/f² above the
    rotor's modes; an N = 2 waviness' m-th order is an m-th power product, far weaker).
    Where the run has an envelope analysis (``ev.envelope_in_run``) the comb is counted in
    the velocity (or acceleration) record only (h5): the displacement's receptance rolls the
    high orders off (1/f² above the rotor's modes), so there a spall shows 2·BSF and its
    first harmonic like an N = 2 waviness, and an inner spall's dense lines h·BPFI ± m·f_s
    could fill a cage-modulated ball comb there (an SKF 6205 inner spall with an
    accelerometer was called a ball defect 0.91 from its displacement lines); velocity keeps
    the pulse train's breadth (f·X), and the envelope misses a spall whose impacts are too
    weak for its band (simulated dv runs: the comb broad over 2…12·BSF, the envelope's SK
    0.06). Displacement-only runs are judged in displacement, over every line down to the
    detection limit (:attr:`DistributedEvidence.comb_peaks`).
    """
    if ev.envelope_in_run and ev.quantity not in (Quantity.VELOCITY, Quantity.ACCELERATION):
        return None  # h5: counted in the velocity record, where the high orders pass
    pe = ev.comb_peaks
    combs = _BallCombs.of(ev, th)
    # h3: a comb over spall_comb_min_orders occupied orders with a cage-modulated 2·BSF is
    # a pulse train when it falls no faster than one (an N = 2 waviness' products are far
    # weaker and die out by 6·BSF)
    touched = combs.touched
    wide = (2 in combs.orders and len(touched) >= th.spall_comb_min_orders
            and math.gcd(*touched) == 2)
    if not (combs.broad or wide):
        return None
    higher = [n for n in touched if n >= 4]
    e2 = combs.order_energy(2)
    top = max(higher, key=combs.order_energy)
    decay = 10 * math.log10(e2 / combs.order_energy(top))
    # a pulse train falls at most as a step's 1/h, seen through the rotor's mass line
    # (1/f² in displacement, 1/f in velocity): a comb none of whose higher orders is within
    # that reach of 2·BSF is a waviness' weak products
    if wide and not any(10 * math.log10(e2 / combs.order_energy(n))
                        <= _pulse_train_decay_db(ev.quantity, n, th) for n in higher):
        wide = False
        if not combs.broad:
            return None
    breadth = len(touched)
    frac = sum(combs.order_energy(n) for n in touched) / pe.total
    excess = (10 * math.log10(1 + th.waviness_fraction_gain * frac)
              + th.db_per_extra_line * (breadth - 1))
    contrast = th.spall_comb_max_decay_db - decay if combs.broad else -math.inf
    if wide:
        contrast = max(contrast, th.db_per_extra_line * (breadth - th.spall_comb_min_orders + 1))
    conf = confidence(excess, contrast, th)
    if conf <= 0:
        return None
    return Hypothesis(FaultType.BALL_DEFECT, conf, min(1.0, 2 * frac),
                      f"line spectrum: ball comb at the even orders "
                      f"{', '.join(map(str, touched))}·BSF (cage-modulated at "
                      f"{', '.join(map(str, combs.orders))}; no common divisor beyond 2: no "
                      f"wave order N ≥ 4 makes them), 2·BSF {decay:+.1f} dB re {top}·BSF (a "
                      f"spall's comb falls slowly and reaches many orders; an N = 2 waviness "
                      f"has weaker nonlinear harmonics that die out by 6·BSF): "
                      f"{_fmt(combs.any_hit)}{_kept_text(pe)}")


def combination_name(freq_hz: float, f_vc: float, shaft_hz: float, order: int,
                     harmonics: int = 1) -> str:
    """The member of ``|q·f_vc ∓ n·N·f_s|`` (q ≥ 1, n ≤ ``harmonics``) nearest ``freq_hz``,
    e.g. ``4VC−9X`` (``3VC−18X`` for n = 2)."""
    best = (math.inf, "")
    for n in range(1, harmonics + 1):
        m = n * order
        q = np.arange(1, int((m * shaft_hz + freq_hz) / f_vc) + 2)
        diff = q * f_vc - m * shaft_hz
        f = np.concatenate([np.abs(diff), q * f_vc + m * shaft_hz])
        i = int(np.argmin(np.abs(f - freq_hz)))
        k = int(q[i % q.size])
        vc = "VC" if k == 1 else f"{k}VC"
        name = (f"{vc}+{m}X" if i >= q.size else
                f"{vc}−{m}X" if diff[i] > 0 else f"{m}X−{vc}")
        if abs(f[i] - freq_hz) < best[0]:
            best = (abs(f[i] - freq_hz), name)
    return best[1]


def _single_ball_comb_hz(ev: DistributedEvidence, th: ClassifierThresholds, top_hz: float
                         ) -> np.ndarray:
    """The single-ball comb ``|m·2BSF + k·FTF|`` (m = 1…``ball_comb_harmonics``, any k) and
    the cage harmonics ``k·FTF`` (k not a multiple of Nb) up to about ``top_hz`` (Hz): the
    lines of one defective ball (a spall, or waviness of any even order N) modulated by its
    orbit with the cage; a race pattern shared by all balls cannot produce them."""
    pe = ev.comb_peaks
    f_c = pe.f_cage
    k_c = np.arange(1, int(top_hz / f_c) + 2)
    k_all = np.arange(-k_c[-1] - 1, k_c[-1] + 2)
    return np.concatenate([k_c[k_c % ev.bearing.n_balls != 0] * f_c] + [
        np.abs(m * 2 * pe.f_bsf + k_all * f_c) for m in range(1, th.ball_comb_harmonics + 1)])


def rule_inner_race_waviness(ev: DistributedEvidence, th: ClassifierThresholds
                             ) -> Hypothesis | None:
    """Inner-race waviness of order N: ``|q f_vc ∓ N f_s|`` not explained otherwise, the
    order with most energy among those standing out of the torus orders N ± 1 (beside a 1X
    line N ± (torus_max_m + 1), beyond the reach of its own unbalance sidebands)."""
    pe = ev.comb_peaks
    if not pe.strong:
        return None
    balls = _BallCombs.of(ev, th)
    # with a measured VC line the torus lines are those within the tolerance of |q f_vc ±
    # m f_s| (explained beside a 1X line); the slip-wide kinematic labels are not used
    cand = [p for p in pe.strong if p not in pe.explained
            and (pe.vc_measured or p not in pe.torus)
            and not (balls.best[2] and p in balls.any_hit)]
    inner = _InnerLines.of(ev, th)
    f_s = ev.shaft_hz
    # the single-ball comb |m·2BSF + k·FTF|: one defective ball (a spall, or waviness of any
    # even order N) modulated by its orbit with the cage, and for m = 0 the cage harmonics
    # (k not a multiple of Nb: those are VC lines). A race pattern shared by all balls
    # cannot produce them: a line nearer to this comb than to its inner-race line is not
    # inner-race evidence (nearest family wins)
    f_ball = _single_ball_comb_hz(ev, th, max((p.freq_hz for p in cand), default=0.0))
    d_ball = {id(p): float(np.min(np.abs(f_ball - p.freq_hz))) for p in cand}
    combs: list[tuple[float, int, list[LabelledPeak], list[LabelledPeak]]] = []
    orders: list[int] = []  # every order with ≥ 2 lines (breadth of the comb)
    m_side = np.arange(1, th.torus_max_m + 1) if pe.a1x > 0 else np.zeros(0, dtype=int)
    for order in range(inner.n_min, inner.n_max + 1):
        f, t = inner.family(pe, f_s, order)
        hit = [p for p in _hits_within(cand, f, t)
               if np.min(np.abs(f - p.freq_hz)) < d_ball[id(p)]]
        # the fundamental n = 1 carries most of the family's energy (the contact is only
        # weakly nonlinear), else the lines are the fundamentals of order n·N
        e1 = _sum2(_hits_within(hit, *inner.family(pe, f_s, order, harmonics=1)))
        if not hit or 2 * e1 < _sum2(hit):
            continue
        # beside a 1X line the rotating load of the unbalance modulates every line of the
        # order at f_s: its sidebands ±m·f_s are members of the comb (an order 36 = 4·Nb at
        # 5771 rpm showed 4·BPFI ± 1X 30 dB over 4·BPFI itself)
        f_side = np.abs(np.concatenate([[p.freq_hz + s * m * f_s for p in hit]
                                        for m in m_side for s in (-1, 1)] or [[]]))
        side = [p for p in cand if p not in hit and _near(p, f_side, pe.tol_hz)
                and np.min(np.abs(f_side - p.freq_hz)) < d_ball[id(p)]]
        # the sidebands are the modulation of the order's own lines: one more observation
        # of them, counted once (the neighbour orders they fall on stay a torus contrast)
        if len(hit) + bool(side) >= th.min_comb_lines:
            orders.append(order)
            combs.append((_sum2(hit), order, hit, side))
    if not combs:
        return None
    # any shaft-synchronous mixing with the VC response (an unbalance, a loose bearing's
    # nonlinear contact) is a torus of bases f_s and f_vc whose combination lines
    # |q·f_vc ± m·f_s| fill every order m, with a smooth decay in m; a race pattern fixed to
    # the shaft forces only multiples of N·f_s, so order N must stand out of its neighbours.
    # Beside a 1X line the rotating load puts the order's own sidebands ±m·f_s (m ≤
    # torus_max_m) on orders N ± m: the neighbours judged are then the first orders beyond
    # that reach, N ± (torus_max_m + 1), which only the torus' decay fills (h7); an order
    # whose lower neighbour would be order 0, the VC response the unbalance modulates, lies
    # inside the reach of the unbalance's own sidebands and cannot stand out of them
    reach = th.torus_max_m + 1 if pe.a1x > 0 else 1

    def below_own(order: int, m: int) -> int | None:
        # a neighbour m's Hertz harmonic n·m = N is order N's fundamental (N = 8, m = 4),
        # no torus line of m: its family is taken up to the harmonic below
        n = order // m
        return n - 1 if order % m == 0 and n <= inner.harmonics else None

    def standout_db(energy: float, order: int, hit: list[LabelledPeak]) -> float:
        if order - reach < 1:
            return -math.inf
        e_nb = max(_sum2([p for p in _hits_within(pe.strong, *inner.family(
                              pe, f_s, m, harmonics=below_own(order, m)))
                          if p not in hit])
                   for m in (order - reach, order + reach))
        return 10 * math.log10(energy / e_nb) if e_nb > 0 else math.inf

    # the order reported is the one with most energy among those that stand out (h7): the
    # families of ~40 orders overlap and a torus order beside them (orders 4–8 of an
    # unbalance) can hold more energy than the race's own lines without standing out; when
    # none stands out, the most energetic order is reported with its (failing) contrast
    # and an order chosen over a more energetic one needs a comb of its own lines
    # (min_comb_lines): one own line and its sideband ±m·f_s fit orders N and N ± m alike
    # (the contrasts are computed in order of energy up to the first that stands out)
    combs.sort(key=lambda x: x[0], reverse=True)
    chosen = (standout_db(*combs[0][:3]), combs[0])
    if chosen[0] < th.torus_standout_db:
        for comb in combs[1:]:
            if len(comb[2]) < th.min_comb_lines:
                continue
            c = standout_db(*comb[:3])
            if c >= th.torus_standout_db:
                chosen = (c, comb)
                break
    contrast, (energy, order, hit, side) = chosen
    frac = energy / pe.total
    n = len(hit) + bool(side)
    c_lines = th.db_per_extra_line * (n - 1)
    c_lines = min(c_lines, contrast - th.torus_standout_db)
    neighbours = "N ± 1" if reach == 1 else f"N ± {reach}"
    standout = (f"; {contrast:+.1f} dB over the torus orders {neighbours}"
                if math.isfinite(contrast) else f"; no torus lines at orders {neighbours}"
                if contrast > 0 else "; within the reach of the unbalance's own sidebands")
    nx = [p for p in pe.strong if p.kind is LineKind.SHAFT_HARMONIC and p.harmonic == order]
    return Hypothesis(
        FaultType.INNER_RACE_WAVINESS,
        confidence(10 * math.log10(1 + th.waviness_fraction_gain * frac)
                   + th.db_per_extra_line * (n - 1), c_lines, th),
        min(1.0, 2 * frac),
        f"lines |q·f_vc − N·f_s| of wave order N = {order}: "
        + _fmt(hit, name=lambda p: combination_name(p.freq_hz, pe.f_vc, f_s, order,
                                                       inner.harmonics))
        + (f"; unbalance sidebands ±m·f_s: {_fmt(side)}" if side else "")
        + (f"; {order}X present" if nx else "") + standout
        + f"; orders with lines: {', '.join(map(str, orders))}" + _kept_text(pe),
        wave_order=order)


@dataclass(frozen=True, slots=True)
class _InnerSpallComb:
    """The unexplained peaks on the inner-race spall lattice ``h·BPFI + l·f_s`` (h4).

    The line ``h·BPFI + l·f_s = (h·Nb + l)·f_s − h·f_vc`` is the member q = h of the
    inner-race wave order ``N = h·Nb + l`` (docs/model.md §4.2); ``|l| ≤
    th.inner_spall_max_sideband``, each peak assigned to its nearest lattice member within
    the VC-scaled line tolerance. ``orders[k]`` holds the orders N present whose nearest
    multiple of Nb is ``k·Nb`` (one cluster per ball-pass harmonic; an order halfway between
    two harmonics has lines at both, but belongs to one cluster).
    """

    lines: tuple[LabelledPeak, ...]
    orders: dict[int, tuple[int, ...]]
    bpfi_hz: float

    @classmethod
    def of(cls, ev: DistributedEvidence, th: ClassifierThresholds) -> _InnerSpallComb:
        pe = ev.peaks
        f_s, nb = ev.shaft_hz, ev.bearing.n_balls
        bpfi = nb * (f_s - pe.f_cage)  # BPFI = Nb (f_s − f_c), f_c fixed by the VC line
        if not pe.strong or bpfi <= 0:
            return cls((), {}, bpfi)
        top = max(p.freq_hz for p in pe.strong) + pe.tol_hz
        n_l = th.inner_spall_max_sideband
        h = np.arange(1, int((top + n_l * f_s) / bpfi) + 2)
        ll = np.arange(-n_l, n_l + 1)
        hh, lg = (a.ravel() for a in np.meshgrid(h, ll, indexing="ij"))
        f = hh * bpfi + lg * f_s
        t = pe.tol_hz + pe.slip_tol * hh * bpfi
        # nearest family wins, as for the waviness rules: a line nearer to the single-ball
        # comb than to its lattice member is no inner-race evidence (a ball spall's dense
        # velocity lines filled the lattice of 3 of 23 simulated ball spalls)
        f_ball = _single_ball_comb_hz(ev, th, top) if pe.f_cage > 0 else np.zeros(0)
        lines: list[LabelledPeak] = []
        orders: dict[int, set[int]] = {}
        for p in pe.strong:
            if p in pe.explained:
                continue
            d = np.abs(f - p.freq_hz)
            i = int(np.argmin(d - t))
            if d[i] <= t[i] and not (f_ball.size and np.min(np.abs(f_ball - p.freq_hz)) < d[i]):
                lines.append(p)
                n = int(hh[i] * nb + lg[i])
                orders.setdefault((n + nb // 2) // nb, set()).add(n)
        return cls(tuple(lines), {k: tuple(sorted(v)) for k, v in sorted(orders.items())},
                   bpfi)

    @property
    def broad(self) -> tuple[int, ...]:
        """The clusters k holding two consecutive wave orders N and N + 1."""
        return tuple(k for k, v in self.orders.items() if any(x + 1 in v for x in v))


def rule_inner_spall_comb(ev: DistributedEvidence, th: ClassifierThresholds
                          ) -> Hypothesis | None:
    """Inner-race spall from the line spectrum: the more confident of the lattice among the
    analysis channel's strong peaks (:func:`_inner_spall_from_peaks`) and the lattice's
    breadth on every channel (:func:`rule_inner_spall_lattice`, h4)."""
    return _more_confident(_inner_spall_from_peaks(ev, th), rule_inner_spall_lattice(ev, th))


def _inner_spall_from_peaks(ev: DistributedEvidence, th: ClassifierThresholds
                            ) -> Hypothesis | None:
    """Inner-race spall from the line spectrum (h4): consecutive wave orders at several
    ball-pass harmonics at once.

    The line ``h·BPFI + l·f_s`` is the member q = h of the inner-race wave order
    ``N = h·Nb + l`` (docs/model.md §4.2). A spall is a point of the rotating ring: its
    profile holds every wave order at once (flat up to ``2π/w``), so around each multiple
    k·Nb it fills consecutive orders N, N + 1 (the shaft sidebands of k·BPFI, weighted by the
    load zone, which is fixed in space while the defect turns). One waviness order N holds
    only its multiples n·N (N ≥ 2), never consecutive orders; an unbalance modulates its
    lines at ±m·f_s into the orders N ± m, but only around N and 2N. So consecutive orders
    around ``inner_spall_min_harmonics`` = 3 multiples of Nb are a spall. Judged in every
    run; the envelope rules add the impacts where they run. Simulated (two fresh draws of
    150 and the inner-race draws of a third; displacement and velocity records): 47 of 66
    inner spalls, single or beside an unbalance, reach three such clusters; none of the
    other 297 runs of any type, inner-race waviness included.
    Score: excess ``10 log10(1 + 20 f) + 3 dB`` per cluster beyond the first (``f`` the
    lattice's share of the line energy), contrast 3 dB per cluster beyond the two a
    waviness order can fill.
    """
    pe = ev.peaks
    comb = _InnerSpallComb.of(ev, th)
    broad = comb.broad
    if len(broad) < th.inner_spall_min_harmonics:
        return None
    frac = _sum2(comb.lines) / pe.total
    excess = (10 * math.log10(1 + th.waviness_fraction_gain * frac)
              + th.db_per_extra_line * (len(broad) - 1))
    conf = confidence(excess, th.db_per_extra_line * (len(broad) - 2), th)
    if conf <= 0:
        return None
    sides = "; ".join(f"near {k}·Nb: N = {', '.join(map(str, comb.orders[k]))}"
                      for k in broad)
    return Hypothesis(
        FaultType.INNER_RACE_DEFECT, conf, min(1.0, 2 * frac),
        f"line spectrum: inner-race spall lattice h·BPFI + l·f_s (BPFI {comb.bpfi_hz:.2f} Hz) "
        f"with consecutive wave orders N = h·Nb + l at {len(broad)} harmonics ({sides}); "
        f"{len(comb.lines)} lines hold {100 * frac:.0f} % of the line energy: "
        f"{_fmt(comb.lines)} (a point defect holds consecutive wave orders h·Nb + l; one "
        f"waviness order N only its multiples, at most two harmonics){_kept_text(pe)}")


def _lattice_hypothesis(ev: DistributedEvidence, th: ClassifierThresholds,
                        family: LatticeFamily, rival: LatticeFamily, fault: FaultType
                        ) -> Hypothesis | None:
    """The spall of ``family`` from its lattice's breadth on the channel where it is broadest
    (h4): excess 3 dB (``db_per_extra_line``, each further harmonic an independent
    observation of the same pulse train) per occupied harmonic from
    ``spall_lattice_min_harmonics`` on, contrast 3 dB per harmonic over the larger of the
    ``rival`` lattice's breadth on any channel of the record (an inner spall's dense lines
    touch the ball comb and a ball spall's the inner lattice, never as broadly as their own)
    and the breadth of the channel's null lattice, shifted by half a sideband spacing (what a
    dense line spectrum fills by coincidence: an outer spall swept by a large unbalance's
    rotating load filled a ball comb of 8 harmonics)."""
    own = [x for x in ev.lattices if x.family is family]
    if not own:
        return None
    best = max(own, key=lambda x: (x.breadth, x.best_level_db))
    n = best.breadth
    if n < th.spall_lattice_min_harmonics:
        return None
    other = max((x.breadth for x in ev.lattices if x.family is rival), default=0)
    # the record's other lines fill a lattice by coincidence as far as they fill its null
    # lattice (every member shifted by half a sideband spacing, where no defect has lines)
    chance = best.null_breadth
    excess = th.db_per_extra_line * (n - th.spall_lattice_min_harmonics + 1)
    conf = confidence(excess, th.db_per_extra_line * (n - max(other, chance)), th)
    if conf <= 0:
        return None
    searched = len(best.sides)
    occ = best.occupied
    what = ("consecutive wave orders h·Nb + l, l + 1 at" if family is LatticeFamily.INNER
            else "a line 2h·BSF + k·FTF at every")
    return Hypothesis(
        fault, conf, min(1.0, n / max(1, searched)),
        f"line lattice on {best.channel}: {family.value} with {what} harmonic h of "
        f"{', '.join(map(str, occ[:12]))}{' …' if len(occ) > 12 else ''} ({n} of {searched} "
        f"searched; the {rival.value} occupies at most {other}, the null lattice "
        f"{chance}); strongest line "
        f"{best.best_level_db:.0f} dB over the floor (a spall's force steps have a Fourier "
        f"series falling as 1/h, so its lines hold many harmonics; a waviness raises only "
        f"the lines its order selects){_kept_text(ev.peaks)}")


def rule_inner_spall_lattice(ev: DistributedEvidence, th: ClassifierThresholds
                             ) -> Hypothesis | None:
    """Inner-race spall from the breadth of its lattice ``h·BPFI + l·f_s`` on every channel
    (h4): consecutive orders ``l, l + 1`` at ``spall_lattice_min_harmonics`` or more of the
    first ``spall_lattice_harmonics`` BPFI harmonics, measured at the predicted lines (not
    among the strongest peaks of the analysis channel, which a displacement record's 1/f²
    and the disc's large RMS leave to the low harmonics)."""
    return _lattice_hypothesis(ev, th, LatticeFamily.INNER, LatticeFamily.BALL,
                               FaultType.INNER_RACE_DEFECT)


def rule_ball_spall_lattice(ev: DistributedEvidence, th: ClassifierThresholds
                            ) -> Hypothesis | None:
    """Ball spall from the breadth of its comb ``2h·BSF + k·FTF`` on every channel (h4): a
    line at every harmonic from 2·BSF up to at least the ``spall_lattice_min_harmonics``-th
    (a spalled ball strikes both races once per spin: a pulse train of period π in the spin
    angle, whose fundamental is 2·BSF; a wavy ball of order N ≥ 4 leaves 2·BSF empty and
    one of order 2 reaches 4 or 6·BSF with its nonlinear products)."""
    return _lattice_hypothesis(ev, th, LatticeFamily.BALL, LatticeFamily.INNER,
                               FaultType.BALL_DEFECT)


@dataclass(frozen=True, slots=True)
class Rule:
    """One rule: the fault type it scores and its function of the evidence."""

    fault_type: FaultType
    score: Callable[[DistributedEvidence, ClassifierThresholds], Hypothesis | None]


#: the distributed-fault rules of rolling-element bearings, one per fault type (outer-race
#: waviness: :func:`~fault_analyzer_node.vc_baseline.outer_waviness_hypothesis`; localized
#: defects: :func:`~fault_analyzer_node.classify.classify_defects`; fluid-film bearings:
#: :func:`~fault_analyzer_node.classify.classify_fluid_film`)
RULES: tuple[Rule, ...] = (
    Rule(FaultType.EXCESSIVE_CLEARANCE, rule_excessive_clearance),
    Rule(FaultType.UNBALANCE, rule_unbalance),
    Rule(FaultType.BALL_WAVINESS, rule_ball_waviness),
    Rule(FaultType.INNER_RACE_WAVINESS, rule_inner_race_waviness),
    Rule(FaultType.BALL_DEFECT, rule_ball_spall_comb),  # h4: the comb's breadth, no envelope
    Rule(FaultType.INNER_RACE_DEFECT, rule_inner_spall_comb),  # h4: the lattice's breadth
)


def distributed_hypotheses(ev: DistributedEvidence, th: ClassifierThresholds
                           ) -> list[Hypothesis]:
    """Every rule of :data:`RULES` on the evidence (unranked; None results left out)."""
    if not ev.peaks.strong:
        return []
    return [h for rule in RULES if (h := rule.score(ev, th)) is not None]


def outer_spall_from_impacts(scores: Sequence[DefectScore], impulsive: Impulsiveness | None,
                             *, n_balls: int, th: ClassifierThresholds) -> Hypothesis | None:
    """Outer-race spall where no healthy reference judges the BPFO family (h5).

    BPFO = f_vc: every loaded bearing's balls put a comb there as they enter the load zone,
    so a velocity record without a baseline (or a record whose analysis channel is not the
    baseline's) does not score the outer-race family
    (:func:`~fault_analyzer_node.classify.classify_defects`). A spall also makes *impacts*,
    which no smooth ball passage does: where the band's spectral kurtosis lies beyond the
    bound ``2·Nb − 2`` of any smooth modulation
    (:func:`~fault_analyzer_node.classify.impact_certainty` > 0) the BPFO family is scored
    after all, its confidence scaled by that certainty. None without impulsiveness, in a band
    below the sensor's dynamic range, or without proven impacts.
    """
    if impulsive is None or not scores or impulsive.band_level_db < -th.dynamic_range_db:
        return None
    p_imp = impact_certainty(impulsive.spectral_kurtosis, n_balls, th)
    if p_imp <= 0.0:
        return None
    others = tuple(t for t in scores[0].energy_db if t is not FaultType.OUTER_RACE_DEFECT)
    found = classify_defects(scores, th, kurtosis=impulsive.spectral_kurtosis,
                             n_balls=n_balls, exclude=others)
    if not found:
        return None
    h = found[0]
    return replace(h, confidence=h.confidence * p_imp,
                   evidence=f"{h.evidence}; {impulsive.text()}: impacts certain to {p_imp:.2f} "
                            f"(SK over the {smooth_modulation_sk(n_balls):.0f} of any smooth "
                            "ball passage), so the BPFO = f_vc comb is a spall's, scored "
                            f"without a healthy reference and scaled by {p_imp:.2f}")


# ------------------------------------------------------------------ arbitration


_DEFECTS = (FaultType.INNER_RACE_DEFECT, FaultType.OUTER_RACE_DEFECT, FaultType.BALL_DEFECT)
_WAVINESS = (FaultType.INNER_RACE_WAVINESS, FaultType.BALL_WAVINESS)
#: faults that amplify the 1X response of an unbalance (docs/model.md §4.3, §6.8)
_AMPLIFIERS = (FaultType.EXCESSIVE_CLEARANCE, FaultType.FLUID_FILM_WHIRL)


def _yield_to(h: Hypothesis, c: float, why: str) -> Hypothesis:
    """``h`` with its score scaled by ``1 − c`` and the reason added to its evidence."""
    return replace(h, confidence=h.confidence * (1.0 - c),
                   evidence=h.evidence + f"; scaled by 1 − {c:.2f} ({why})")


def arbitrate(groups: Sequence[Sequence[Hypothesis]], th: ClassifierThresholds, *,
              keep_all: bool = False) -> list[Hypothesis]:
    """The one arbitration of the hypotheses of one machine (see the module docstring).

    Parameters
    ----------
    groups : sequence of sequences of Hypothesis
        The rules' hypotheses per record of the run.
    th : ClassifierThresholds
    keep_all : bool
        Keep the hypotheses below ``th.report_confidence`` (for the rule tests).

    Returns
    -------
    list of Hypothesis
        Highest score first.
    """
    best: dict[FaultType, Hypothesis] = {}
    for group in groups:
        for h in group:
            if h.type not in best or h.confidence > best[h.type].confidence:
                best[h.type] = h
    unb = best.get(FaultType.UNBALANCE)
    amp = max((best[t] for t in _AMPLIFIERS if t in best), key=lambda h: h.confidence,
              default=None)
    if unb is not None and amp is not None and not unb.measured:
        # a loose bearing / unstable film ranks before the unbalance response it amplifies
        best[FaultType.UNBALANCE] = replace(
            unb, confidence=unb.confidence * (1.0 - th.yield_to_amplifier * amp.confidence))
    # h3: a ball comb confined to multiples of N·BSF (N ≥ 4) with 2·BSF empty, in every
    # record that shows a ball comb, is one wavy ball of order N: a spall's pulse train has
    # its fundamental at 2·BSF, so a ball defect yields to it; a wavy ball that loses
    # contact strikes too, so it yields neither to that ball defect nor to the impacts
    confirmed_wavy: set[FaultType] = set()
    # the other waviness yields as before, to the envelope's unscaled score: an impulsive
    # record is no smooth inner-race profile's, whichever ball fault struck
    unscaled = dict(best)
    ball_wavy = [h for g in groups for h in g if h.type is FaultType.BALL_WAVINESS]
    if ball_wavy and all(FaultType.BALL_DEFECT in h.excludes for h in ball_wavy):
        wavy_ball = best[FaultType.BALL_WAVINESS]
        confirmed_wavy.add(FaultType.BALL_WAVINESS)
        if FaultType.BALL_DEFECT in best:
            best[FaultType.BALL_DEFECT] = _yield_to(
                best[FaultType.BALL_DEFECT], wavy_ball.confidence,
                f"the ball lines lie at multiples of {wavy_ball.wave_order}·BSF only, "
                "2·BSF empty: a wavy ball, not a spall")
    defect = max((unscaled[t] for t in _DEFECTS if t in unscaled),
                 key=lambda h: h.confidence, default=None)
    if defect is not None:
        # a waviness is a smooth profile: it yields to the most confident localized defect,
        # and to the impacts themselves where the record's spectral kurtosis lies beyond any
        # smooth modulation's (its lines are then the spall's)
        impacts = max(best[t].impacts for t in _DEFECTS if t in best)
        c = max(defect.confidence, impacts)
        why = (f"impacts point to a localized {defect.type.value}" if c == defect.confidence
               else f"the record shows impacts (certainty {impacts:.2f}), which no "
                    "waviness makes")
        race = max((best[t] for t in _DEFECTS if t in best and t is not FaultType.BALL_DEFECT),
                   key=lambda h: h.confidence, default=None)
        for wavy in _WAVINESS:
            if wavy in best and wavy in confirmed_wavy:
                if race is not None:  # only a race defect's own lines can explain it
                    best[wavy] = _yield_to(best[wavy], race.confidence,
                                           f"a localized {race.type.value}")
            elif wavy in best:
                best[wavy] = _yield_to(best[wavy], c, why)
    clear = best.get(FaultType.EXCESSIVE_CLEARANCE)
    spall = best.get(FaultType.OUTER_RACE_DEFECT)
    if clear is not None and spall is not None and clear.measured:
        # h5: the balls of a loose bearing strike the outer race as they enter the load zone,
        # at f_vc = BPFO: an outer-race impact comb is what a measured clearance makes
        best[FaultType.OUTER_RACE_DEFECT] = _yield_to(
            spall, clear.confidence, "a measured excessive clearance makes load-zone impacts "
                                     "at BPFO = f_vc")
    inner = best.get(FaultType.INNER_RACE_WAVINESS)
    if clear is not None and inner is not None and clear.measured:
        # h6: a loose bearing's contact mixes its VC response, its sub-harmonics and its own
        # slow modulation into combination lines spaced by f_vc/2 and f_vc; the inner-race
        # families |q·f_vc − N·f_s| (every q, some 40 orders) are dense enough to catch such
        # a comb by coincidence (a 2.5 × gap at 2624 rpm: the pairs ±17.4 Hz about VC/2 and
        # 3VC/2 read as order 34 at q = 11…14, its load-zone line q = 5 beyond the band): an
        # inner-race waviness yields 1 − c to a measured excessive clearance
        best[FaultType.INNER_RACE_WAVINESS] = _yield_to(
            inner, clear.confidence, "a measured excessive clearance's nonlinear contact "
                                     "makes combination lines that fill the inner-race families")
    outer = best.get(FaultType.OUTER_RACE_WAVINESS)
    other = max((h for t, h in best.items() if t is not FaultType.OUTER_RACE_WAVINESS),
                key=lambda h: h.confidence * h.vc_share, default=None)
    # h5: proven impacts (a spectral kurtosis beyond any smooth modulation's) are a localized
    # defect's; on the outer race its BPFO = f_vc comb is the changed VC response itself
    impacts = max((best[t].impacts for t in _DEFECTS if t in best), default=0.0)
    if outer is not None and impacts > 0 and (
            other is None or impacts > other.confidence * other.vc_share):
        best[FaultType.OUTER_RACE_WAVINESS] = _yield_to(
            outer, impacts, f"the record shows impacts (certainty {impacts:.2f}), which no "
                            "waviness makes: a spall's BPFO = f_vc comb changes the VC lines")
    elif outer is not None and other is not None and other.confidence * other.vc_share > 0:
        best[FaultType.OUTER_RACE_WAVINESS] = _yield_to(
            outer, other.confidence * other.vc_share,
            f"{other.type.value} explains a changed VC response with lines of its own")
    floor = -1.0 if keep_all else th.report_confidence
    return sorted((h for h in best.values() if h.confidence >= floor),
                  key=lambda h: h.confidence, reverse=True)
