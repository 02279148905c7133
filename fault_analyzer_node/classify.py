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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from fault_analyzer_node.impulsive import BROAD_COMB_LINE_DB, Impulsiveness, impacts_shown
from fault_analyzer_node.peaks import floor_prefix_length, noise_floor
from fault_analyzer_node.spectra import Spectrum
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import SignalError
from rotorcm.validation import check_range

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
    "confidence",
    "family_energy_db",
    "impulsiveness",
    "journal_excursion_m",
    "score_defects",
]

#: band of the fluid-film half-frequency whirl in shaft orders (–): oil and gas films whirl at
#: just under half the shaft speed (0.42–0.49X typical); 0.35 and 0.55 leave room for the
#: film's speed dependence and the spectral resolution (docs/classification.md §2b)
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
    """

    type: FaultType
    confidence: float
    severity: float
    evidence: str
    wave_order: int | None = None

    def as_dict(self) -> dict[str, object]:
        """JSON form ``{type, confidence, severity, evidence}`` (+ ``wave_order`` if known)."""
        d: dict[str, object] = {"type": self.type.value, "confidence": round(self.confidence, 3),
                                "severity": round(self.severity, 3), "evidence": self.evidence}
        if self.wave_order is not None:
            d["wave_order"] = self.wave_order
        return d


@dataclass(frozen=True, slots=True)
class ClassifierThresholds:
    """Scales and thresholds of the rules (dimensionless unless stated).

    Attributes
    ----------
    excess_scale_db : float
        x0 of the confidence law (dB).
    contrast_scale_db : float
        c0 of the confidence law (dB).
    min_excess_db : float
        A defect family needs at least this excess over the noise expectation (dB).
    report_confidence : float
        Hypotheses below this confidence are dropped (healthy = none left).
    min_peak_snr : float
        Amplitude-spectrum peaks used as evidence must exceed the floor by this factor.
    dominant_ratio : float
        A(1X)/A(VC) above which 1X "dominates" VC (clearance rule, unbalance scaling) (–).
    baseline_rise_db : float
        Rise of a VC harmonic over the healthy baseline that counts (dB).
    kurtosis_scale : float
        k0 of the impulsiveness factor of localized defects (–).
    dynamic_range_db : float
        Peaks more than this below the strongest peak are ignored by the distributed-fault
        rules (a sensor's dynamic range; noise-free simulations reach 110 dB and their
        window-leakage ripples are not machine lines) (dB).
    clearance_ratio : float
        Journal excursion from the housing centre over the nominal radial gap γ0 from which
        the clearance has grown (excessive clearance): a nominal bearing lets the journal
        reach γ0 plus the Hertz deflection of the loaded balls (docs/model.md §1.3: 4–6 µm at the
        static load, ≈ 1.3 γ0 for the 6306), so 2 (the gap doubled) (–).
    clearance_gap_ratio : float
        The same alarm when the gap itself is measured (the excursion less the Hertz
        deflection under the known bearing load, :mod:`~fault_analyzer_node.clearance`): 1.5,
        the step from the normal to the next radial internal clearance group (ISO 5753-1:
        mean C3 ≈ 1.6 × mean CN for a 30 mm bore) (–).
    """

    excess_scale_db: float = 3.0
    contrast_scale_db: float = 1.5
    min_excess_db: float = 1.0
    report_confidence: float = 0.2
    min_peak_snr: float = 6.0
    dominant_ratio: float = 1.0
    baseline_rise_db: float = 6.0
    kurtosis_scale: float = 1.0
    dynamic_range_db: float = 60.0
    clearance_ratio: float = 2.0
    clearance_gap_ratio: float = 1.5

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


def classify_defects(scores: Sequence[DefectScore], th: ClassifierThresholds, *,
                     kurtosis: float | None = None,
                     baseline_db: Mapping[str, Mapping[str, float]] | None = None,
                     impulsive: Impulsiveness | None = None,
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
    """
    if not scores:
        return []
    if impulsive is not None:
        kurtosis = impulsive.spectral_kurtosis
    families = list(scores[0].energy_db)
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
            shown = impacts_shown(kurtosis, top,
                                  impulsive.kurtosis if impulsive is not None else None)
            conf *= g if shown else 0.0
            evidence += (f"; {impulsive.text()} (impulsiveness {g:.2f})" if impulsive else
                         f"; spectral kurtosis {kurtosis:.2f} (impulsiveness {g:.2f})")
            evidence += (f"; envelope comb of {top} harmonics" if shown else
                         f"; no impacts shown: SK ≤ 2 and an envelope comb of {top} "
                         "harmonics (a smooth modulation's squared envelope holds 1× and 2×) "
                         "or a band of discrete lines (kurtosis ≤ 0)")
        hyps.append(Hypothesis(ftype, conf, 1.0 - math.exp(-excess / 20.0), evidence))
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
    """A peak with its label: frequency (Hz), amplitude (signal unit), SNR (–), label."""

    freq_hz: float
    amplitude: float
    snr: float
    label: str


def _sum2(peaks: Sequence[LabelledPeak]) -> float:
    return float(sum(p.amplitude**2 for p in peaks))


def _fmt(peaks: Sequence[LabelledPeak], n: int = 4,
         name: Callable[[LabelledPeak], str] | None = None) -> str:
    """The ``n`` strongest peaks as ``label f Hz (SNR dB)``; ``name`` names unlabelled ones."""
    top = sorted(peaks, key=lambda p: p.amplitude, reverse=True)[:n]
    return ", ".join(f"{p.label or (name(p) if name else '?')} {p.freq_hz:.2f} Hz "
                     f"(SNR {20 * math.log10(p.snr):.0f} dB)" for p in top)


def _combination_name(freq_hz: float, f_vc: float, shaft_hz: float, order: int) -> str:
    """The member of ``|q·f_vc ∓ N·f_s|`` (q = 1…4) nearest ``freq_hz``, e.g. ``4VC−9X``."""
    f, names = _inner_family(f_vc, shaft_hz, order)
    return names[int(np.argmin(np.abs(f - freq_hz)))]


def _is_unbalance_label(label: str) -> bool:
    """``1X`` or a ``qVC ± mX`` combination line (docs/model.md §4.2 unbalance family)."""
    if label == "1X":
        return True
    for sep in ("+", "-"):
        head, _, tail = label.partition(sep)
        if tail and head.endswith("VC") and tail.endswith("X") and tail[:-1].isdigit():
            return True
    return False


def _is_shaft_label(label: str) -> bool:
    return label.endswith("X") and label[:-1].isdigit()


def _inner_family(f_vc: float, shaft_hz: float, order: int) -> tuple[np.ndarray, list[str]]:
    """``|q·f_vc − m·f_s|`` and ``q·f_vc + m·f_s`` for q = 1…4, m = ``order`` (Hz, > 0), and
    their names (``4VC−9X``, ``9X−VC``, ``VC+9X``)."""
    freqs: list[float] = []
    names: list[str] = []
    for q in range(1, 5):
        vc = "VC" if q == 1 else f"{q}VC"
        diff = q * f_vc - order * shaft_hz
        for f, text in ((abs(diff), f"{vc}−{order}X" if diff > 0 else f"{order}X−{vc}"),
                        (q * f_vc + order * shaft_hz, f"{vc}+{order}X")):
            if f > 0:
                freqs.append(f)
                names.append(text)
    return np.array(freqs), names


def _inner_lines(f_vc: float, shaft_hz: float, order: int) -> np.ndarray:
    """The frequencies of :func:`_inner_family` (Hz)."""
    return _inner_family(f_vc, shaft_hz, order)[0]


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


def _hits(peaks: Sequence[LabelledPeak], freqs: np.ndarray, tol_hz: float
          ) -> list[LabelledPeak]:
    if freqs.size == 0:
        return []
    return [p for p in peaks if np.min(np.abs(freqs - p.freq_hz)) <= tol_hz]


#: harmonics m of 2·BSF in the single-ball comb ``|m·2BSF + k·FTF|`` (as the envelope ball
#: family ``2h·BSF``, h ≤ 4)
BALL_COMB_HARMONICS = 4


def _comb_members(peaks: Sequence[LabelledPeak], base_hz: float, spacing_hz: float,
                  ks: np.ndarray, tol_hz: float) -> set[int]:
    """The k of the comb lines ``base + k·spacing`` that a peak matches within ``tol_hz``."""
    out = set()
    for p in peaks:
        d = np.abs(base_hz + ks * spacing_hz - p.freq_hz)
        if d.min() <= tol_hz:
            out.add(int(ks[int(np.argmin(d))]))
    return out


def classify_distributed(
    peaks: Sequence[LabelledPeak],
    *,
    shaft_hz: float,
    bearing: BearingGeometry,
    resolution_hz: float,
    slip: float,
    motion: str,
    th: ClassifierThresholds,
    journal_excursion_m: float | None = None,
    eccentricity_m: float | None = None,
    unbalance_alarm_m: float = 10e-6,
    hertz_deflection_m: float | None = None,
    baseline_lines: Sequence[tuple[float, float]] = (),
) -> list[Hypothesis]:
    """Hypotheses for unbalance, clearance and waviness from labelled peaks (rolling bearings;
    fluid-film whirl is scored by :func:`classify_fluid_film`).

    The measured VC line (label ``VC``) fixes the actual cage speed: the waviness and ball
    line sets are computed with ``f_c = f_vc,measured / Nb`` and matched within two bins;
    without a VC line the kinematic values and the ``slip`` tolerance are used.

    Parameters
    ----------
    peaks : sequence of LabelledPeak
        Peaks of the amplitude spectrum, labelled with
        :func:`~fault_analyzer_node.families.label_peaks`; those below ``th.min_peak_snr``
        are ignored.
    shaft_hz : float
        Shaft speed (Hz).
    bearing : BearingGeometry
    resolution_hz : float
        Spectral resolution (Hz).
    slip : float
        Allowed relative deviation of bearing frequencies (used without a VC line).
    motion : str
        Motion type (``period-1``, ``period-<k>``, ``quasi-periodic``, ``chaotic``,
        ``unknown``).
    th : ClassifierThresholds
    journal_excursion_m : float, optional
        Measured journal excursion from the housing centre (m, :func:`journal_excursion_m`).
        When given, excessive clearance is decided geometrically against
        ``clearance_ratio · bearing.radial_gap_m`` instead of by the 1X/VC ratio (which
        also grows with unbalance and speed).
    eccentricity_m : float, optional
        Mass eccentricity of the disc measured from its force balance (m,
        :func:`~fault_analyzer_node.unbalance.estimate_eccentricity`). When given, unbalance
        is reported only when it reaches ``unbalance_alarm_m`` (m), with the excess over
        it as the evidence; a 1X line below the alarm is a tolerated residual unbalance.
    unbalance_alarm_m : float
        Permissible residual eccentricity (m).
    hertz_deflection_m : float, optional
        Hertz deflection of the journal under the known bearing load (m,
        :func:`~fault_analyzer_node.clearance.hertz_deflection_m`): the gap is then the
        excursion less it, judged against ``th.clearance_gap_ratio``.
    baseline_lines : sequence of (order, amplitude)
        Lines of the same machine when healthy (shaft orders, amplitudes): a peak the
        healthy run already had within the matching tolerance and not raised by
        ``th.baseline_rise_db`` is no evidence for the waviness rules (the torus lines of a
        residual unbalance, the machine's own resonances).

    Returns
    -------
    list of Hypothesis
        Unsorted.
    """
    strong = [p for p in peaks if p.snr >= th.min_peak_snr]
    if not strong:
        return []
    a_min = max(p.amplitude for p in strong) * 10 ** (-th.dynamic_range_db / 20)
    strong = [p for p in strong if p.amplitude >= a_min]
    total = _sum2(strong)
    fr = bearing.frequencies(shaft_hz)
    a1 = max((p.amplitude for p in strong if p.label == "1X"), default=0.0)
    vc = [p for p in strong if p.label == "VC" or (p.label.endswith("VC")
                                                   and p.label[:-2].isdigit())]
    vc1 = [p for p in vc if p.label == "VC"]
    avc = max((p.amplitude for p in vc1), default=0.0)
    if vc1:
        scale = max(vc1, key=lambda p: p.amplitude).freq_hz / fr.vc_hz
        tol = 0.5 * resolution_hz
        slip_tol = 0.0
    else:
        scale, tol, slip_tol = 1.0, 2.0 * resolution_hz, slip
    f_vc, f_c, f_b = fr.vc_hz * scale, fr.ftf_hz * scale, fr.bsf_hz * scale
    out: list[Hypothesis] = []
    x1 = 0.0
    if a1 > 0:
        x1 = 20 * math.log10(max(p.snr for p in strong if p.label == "1X") / th.min_peak_snr)
    # 1X over VC (dB). A missing VC line is evidence of absence: VC lies below the detection
    # limit (min_peak_snr × floor), so 1X exceeds it by at least x1, the 1X line's excess
    # over that limit (floor taken at 1X); None without a 1X line
    if a1 > 0 and avc > 0:
        ratio_db: float | None = 20 * math.log10(a1 / avc)
        ratio_text = f"1X {ratio_db:+.1f} dB re VC"
        dominance = f"1X dominates VC by {ratio_db:.1f} dB ({a1:.3g} vs {avc:.3g})"
    elif a1 > 0:
        ratio_db = x1
        ratio_text = (f"no VC line above the floor: 1X exceeds its detection limit by "
                      f"≥ {x1:.1f} dB")
        dominance = f"1X dominates VC: {ratio_text}"
    else:
        ratio_db, ratio_text, dominance = None, "no 1X line", ""

    # clearance measured geometrically: journal excursion over the nominal gap [docs/model.md §1.3]
    geometric = journal_excursion_m is not None and bearing.radial_gap_m > 0
    gap0 = bearing.radial_gap_m
    limit = th.clearance_ratio
    gap_ratio = journal_excursion_m / gap0 if geometric else 0.0  # type: ignore[operator]
    gap_text = ""
    if geometric and hertz_deflection_m is not None:  # the gap itself: excursion − δ(W)
        gap_m = journal_excursion_m - hertz_deflection_m  # type: ignore[operator]
        gap_ratio, limit = gap_m / gap0, th.clearance_gap_ratio
        gap_text = (f"journal excursion {journal_excursion_m * 1e6:.1f} µm less the Hertz "
                    f"deflection {hertz_deflection_m * 1e6:.1f} µm under the bearing load: gap "
                    f"{gap_m * 1e6:.1f} µm = {gap_ratio:.2f} × the nominal {gap0 * 1e6:.1f} µm "
                    f"(alarm {limit:g} ×)")
    loose = geometric and gap_ratio >= limit
    if geometric and not gap_text:
        gap_text = (f"journal excursion {journal_excursion_m * 1e6:.1f} µm = {gap_ratio:.2f} "
                    f"× the nominal gap {gap0 * 1e6:.1f} µm (alarm {limit:g} ×)")
    sub = [p for p in strong if "/" in p.label]
    frac_sub = _sum2(sub) / total
    irregular = motion == "chaotic" or (motion.startswith("period-") and motion != "period-1")
    dominant = ratio_db is not None and ratio_db > 20 * math.log10(th.dominant_ratio)
    c_extra = 10 * math.log10(1 + 10 * frac_sub) + (3.0 if irregular else 0.0)
    # spectral clearance signature: the dominant line moves from VC to 1X
    # [docs/model.md §4.3, §4.4].
    # 1X over VC is necessary but grows with unbalance × ω² just as well, so it gives no
    # contrast between the two; only the nonlinear signs of a loose bearing (subharmonics,
    # irregular motion; docs/model.md §4.3) do
    conf_spectral = confidence(x1, c_extra, th) if dominant else 0.0
    conf_loose = 0.0
    if loose:  # the journal moves further than γ0 + Hertz deflection allows; the spectral
        # signature, now attributable to the clearance, counts as a second view
        attributed = (confidence(x1, ratio_db + c_extra, th)
                      if dominant and ratio_db is not None else 0.0)
        conf_loose = max(attributed, confidence(
            20 * math.log10(gap_ratio / limit) + 3.0,
            20 * math.log10(gap_ratio) + c_extra, th))
        out.append(Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf_loose,
                              min(1.0, 20 * math.log10(gap_ratio) / 20.0),
                              f"{gap_text}; {ratio_text}; motion {motion}; "
                              f"subharmonics: {_fmt(sub) or 'none'}"))

    # unbalance: 1X with qVC ± mX combination lines [docs/model.md §4.2]
    unb = [p for p in strong if _is_unbalance_label(p.label)]
    if a1 > 0:
        frac = _sum2(unb) / total
        c_lines = 10 * math.log10(1 + 10 * frac)
        text = (f"1X line and unbalance sidebands qVC±mX hold {100 * frac:.0f} % "
                f"of the line energy: {_fmt(unb)}")
        conf = confidence(x1, c_lines, th)
        if eccentricity_m is not None:  # the force balance measures the cause itself
            g = eccentricity_m * 2 * math.pi * shaft_hz * 1e3
            conf = (confidence(20 * math.log10(eccentricity_m / unbalance_alarm_m) + 3.0,
                               c_lines, th) if eccentricity_m >= unbalance_alarm_m else 0.0)
            text = (f"disc eccentricity {eccentricity_m * 1e6:.1f} µm (G {g:.2g} at "
                    f"{60 * shaft_hz:.0f} rpm) from its force balance, alarm "
                    f"{unbalance_alarm_m * 1e6:.1f} µm; " + text)
        elif loose:  # a loose bearing ranks before the unbalance response it amplifies
            conf *= 1.0 - 0.5 * conf_loose
        elif geometric:
            text += f"; {gap_text}: nominal gap, the 1X level is unbalance response"
        elif dominant:  # a loose bearing's signs rank it before the unbalance it amplifies
            conf *= 1.0 - 0.5 * conf_spectral
        if conf > 0:  # below the alarm a measured eccentricity is a tolerated residual
            out.append(Hypothesis(FaultType.UNBALANCE, conf, a1 / (a1 + avc), text))

        # excessive clearance without a geometric measurement: the spectral signature alone
        if dominant and ratio_db is not None and conf_spectral > 0 and not geometric:
            out.append(Hypothesis(FaultType.EXCESSIVE_CLEARANCE, conf_spectral,
                                  min(1.0, ratio_db / 20.0 + frac_sub),
                                  f"{dominance}; motion {motion}; subharmonics: "
                                  f"{_fmt(sub) or 'none'}"))

    # ball waviness / single wavy ball: N·BSF + k·FTF (even N, |k| ≤ 4; cage modulation)
    nw_orders = np.arange(2, 21, 2)
    ks = np.arange(-4, 5)
    explained = [p for p in strong if _is_shaft_label(p.label) or p in vc]
    healthy_lines = _in_baseline(strong, baseline_lines, shaft_hz, max(tol, resolution_hz),
                                 th.baseline_rise_db)
    explained += healthy_lines
    if a1 > 0:  # with unbalance, |q f_vc ± m f_s| (m ≤ 3) are unbalance lines [docs/model.md §4.2]
        qq, mm = np.meshgrid(np.arange(0, 5), np.arange(-3, 4))
        f_unb = np.abs(qq * f_vc + mm * shaft_hz).ravel()
        explained += [p for p in strong if _is_unbalance_label(p.label)
                      or np.min(np.abs(f_unb - p.freq_hz)) <= tol]
    best_ball: tuple[float, int, list[LabelledPeak], str] = (0.0, 0, [], "")
    ball_any: list[LabelledPeak] = []
    ball_orders: list[int] = []  # every order with a cage-modulated comb (breadth)
    for nw in nw_orders:
        f = nw * f_b + ks * f_c
        t = tol + slip_tol * nw * f_b
        hit = [p for p in _hits(strong, f[f > 0], t) if p not in explained]
        ball_any += hit
        # cage modulation must show: the Yhland pair N·BSF ± FTF (docs/model.md §4.1), or three
        # comb members at consecutive k (spacing exactly f_c; VC, shaft and inner-race
        # combinations are spaced by f_vc = Nb·f_c, f_s or N·f_s and cannot form one)
        k_hit = _comb_members(hit, nw * f_b, f_c, ks, t)
        why = ("N·BSF ± FTF pair" if {-1, 1} & k_hit else
               "three lines spaced by FTF" if any({k, k + 1, k + 2} <= k_hit for k in ks)
               else "")
        if len(hit) >= 2 and why:
            ball_orders.append(int(nw))
        if len(hit) >= 2 and why and _sum2(hit) > best_ball[0]:
            best_ball = (_sum2(hit), int(nw), hit, why)
    ball_set = best_ball[2]
    kept = (f"; {len(healthy_lines)} lines already in the healthy baseline left out"
            if healthy_lines else "")
    if ball_set:
        frac = best_ball[0] / total
        n = len(ball_set)
        conf = confidence(10 * math.log10(1 + 20 * frac) + 3.0 * (n - 1), 3.0 * (n - 1), th)
        orders = ", ".join(map(str, ball_orders))
        out.append(Hypothesis(FaultType.BALL_WAVINESS, conf, min(1.0, 2 * frac),
                              f"lines N·BSF ± k·FTF of ball wave order N = {best_ball[1]} "
                              f"({best_ball[3]}): {_fmt(ball_set)}; orders with a comb: "
                              f"{orders}{kept}", wave_order=best_ball[1]))

    # inner-race waviness of order N: |q f_vc − N f_s| (q ≥ 1) not explained otherwise
    cand = [p for p in strong if p not in explained and not _is_unbalance_label(p.label)
            and not (ball_set and p in ball_any)]
    n_min = 4 if a1 > 0 else 2
    # the single-ball comb |m·2BSF + k·FTF|: one defective ball (a spall, or waviness of any
    # even order N, N·BSF = (N/2)·2BSF) modulated by its orbit with the cage, and for m = 0
    # the cage harmonics (k not a multiple of Nb: those are VC lines). A race pattern shared
    # by all balls cannot produce them: a line nearer to this comb than to its inner-race
    # line is not inner-race evidence (nearest family wins)
    k_c = np.arange(1, int(max((p.freq_hz for p in cand), default=0.0) / f_c) + 2)
    k_all = np.arange(-k_c[-1] - 1, k_c[-1] + 2)
    f_ball = np.concatenate([k_c[k_c % bearing.n_balls != 0] * f_c] + [
        np.abs(m * 2 * f_b + k_all * f_c) for m in range(1, BALL_COMB_HARMONICS + 1)])
    d_ball = {id(p): float(np.min(np.abs(f_ball - p.freq_hz))) for p in cand}
    best: tuple[float, int, list[LabelledPeak]] = (0.0, 0, [])
    t_inner = tol + slip_tol * 4 * f_vc
    inner_orders: list[int] = []  # every order with ≥ 2 lines (breadth of the comb)
    for order in range(n_min, 4 * bearing.n_balls + 3):
        f = _inner_lines(f_vc, shaft_hz, order)
        hit = [p for p in _hits(cand, f, t_inner) if np.min(np.abs(f - p.freq_hz)) < d_ball[id(p)]]
        if len(hit) >= 2:
            inner_orders.append(order)
        if len(hit) >= 2 and _sum2(hit) > best[0]:
            best = (_sum2(hit), order, hit)
    if best[1]:
        frac = best[0] / total
        n = len(best[2])
        nx = [p for p in strong if p.label == f"{best[1]}X"]
        c_lines = 3.0 * (n - 1)
        # with a 1X line the response is a torus of bases f_s and f_vc whose combination
        # lines |q·f_vc ± m·f_s| fill every order m: the inner-race lines (m = N) coincide
        # with some of them, so order N must stand out from its neighbouring orders N ± 1
        # (a shaft-fixed race pattern of order N forces only multiples of N·f_s)
        standout = ""
        if a1 > 0:
            e_nb = max(_sum2([p for p in _hits(strong, _inner_lines(f_vc, shaft_hz, m),
                                               t_inner) if p not in best[2]])
                       for m in (best[1] - 1, best[1] + 1))
            contrast = 10 * math.log10(best[0] / e_nb) if e_nb > 0 else math.inf
            c_lines = min(c_lines, contrast)
            standout = (f"; {contrast:+.1f} dB over the torus orders N ± 1"
                        if math.isfinite(contrast) else "; no torus lines at orders N ± 1")
        out.append(Hypothesis(FaultType.INNER_RACE_WAVINESS,
                              confidence(10 * math.log10(1 + 20 * frac) + 3.0 * (n - 1),
                                         c_lines, th),
                              min(1.0, 2 * frac),
                              f"lines |q·f_vc − N·f_s| of wave order N = {best[1]}: "
                              + _fmt(best[2], name=lambda p, order=best[1]: _combination_name(
                                  p.freq_hz, f_vc, shaft_hz, order))
                              + (f"; {best[1]}X present" if nx else "") + standout
                              + f"; orders with lines: {', '.join(map(str, inner_orders))}"
                              + kept,
                              wave_order=best[1]))

    return out


def classify_fluid_film(peaks: Sequence[LabelledPeak], *, shaft_hz: float,
                        th: ClassifierThresholds, whirl_alarm_db: float = -50.0,
                        ) -> list[Hypothesis]:
    """Hypotheses for a rotor in a fluid-film (gas/oil journal) bearing.

    No rolling elements, so no VC or defect families: the 1X line is unbalance; a line at
    0.35–0.55 X (the film's half-frequency whirl, docs/model.md §6.8) standing more than
    ``whirl_alarm_db`` above the 1X level is ``fluid_film_whirl`` and ranks first (the
    unbalance confidence is scaled by ``1 − conf_whirl/2``: an unstable film is the
    finding). Below the stability threshold the whirl of the start transient decays, above
    it grows, so its level
    relative to 1X (the severity) grows with rotor mass past the threshold.

    Parameters
    ----------
    peaks : sequence of LabelledPeak
        Labelled amplitude-spectrum peaks (labels ``1X``, ``X/2``, ... or empty).
    shaft_hz : float
        Shaft speed (Hz).
    th : ClassifierThresholds
    whirl_alarm_db : float
        Whirl level relative to 1X (dB) from which it is reported.

    Returns
    -------
    list of Hypothesis
        Unsorted.
    """
    strong = [p for p in peaks if p.snr >= th.min_peak_snr]
    out: list[Hypothesis] = []
    x1 = [p for p in strong if p.label == "1X"]
    a1 = max((p.amplitude for p in x1), default=0.0)
    lo, hi = WHIRL_BAND_X
    whirl = [p for p in strong if lo * shaft_hz <= p.freq_hz <= hi * shaft_hz]
    w = max(whirl, key=lambda p: p.amplitude) if whirl else None
    level_db = 20 * math.log10(w.amplitude / a1) if w is not None and a1 > 0 else (
        0.0 if w is not None else -math.inf)
    if x1:
        p1 = max(x1, key=lambda p: p.amplitude)
        conf = confidence(20 * math.log10(p1.snr / th.min_peak_snr), -level_db, th)
        share = 1.0 / (1 + 10 ** (level_db / 20))
        out.append(Hypothesis(FaultType.UNBALANCE, conf, share,
                              f"1X {p1.freq_hz:.2f} Hz (SNR {20 * math.log10(p1.snr):.0f} dB)"))
    if w is not None and level_db >= whirl_alarm_db:
        conf = confidence(level_db - whirl_alarm_db + 3.0,
                          20 * math.log10(w.snr / th.min_peak_snr), th)
        if out:  # an unstable film ranks before the unbalance it rides on
            u = out[0]
            out[0] = Hypothesis(u.type, u.confidence * (1 - 0.5 * conf), u.severity, u.evidence)
        out.append(Hypothesis(FaultType.FLUID_FILM_WHIRL, conf,
                              min(1.0, 10 ** (level_db / 20)),
                              f"subsynchronous line {w.freq_hz / shaft_hz:.3f}X "
                              f"{w.freq_hz:.2f} Hz at {level_db:.1f} dB re 1X "
                              f"(alarm {whirl_alarm_db:g} dB)"))
    return out
