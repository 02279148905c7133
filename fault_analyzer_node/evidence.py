"""Typed evidence of one analysis window: what the rules judge (no rclpy, no rules here).

The rules of :mod:`~fault_analyzer_node.rules` never look at a spectrum or parse a label;
they read the records of this module:

- :class:`LineKind` of every labelled peak, from the kinematic :class:`~fault_analyzer_node.
  families.Line` it matched (family, harmonic, carrier, sideband order);
- :class:`CombEvidence` per channel, quantity and :class:`EvidenceFamily` (1X and its
  harmonics, sub-harmonics, VC harmonics, the torus orders ``q·f_vc ± m·f_s``, the BPFO / BPFI
  / ball / FTF combs with their sidebands, the whirl band): for each predicted line its level
  against the local moving-median floor (dB, so a missing line is a measured *absence*, a
  level below the detection limit, never a stand-in value), the number of members present and
  the harmonic decay (dB per harmonic);
- :class:`JournalEvidence`: the journal excursion against the nominal gap;
- :class:`BaselineDelta`: per channel and VC harmonic the change (dB) against a healthy
  baseline of the same machine;
- :class:`PeakEvidence`: the strong peaks of the analysis channel attributed to the kinematic
  families of docs/model.md §4 (shaft, VC, unbalance torus, single-ball comb, lines the
  healthy baseline already had), the input of the distributed-fault rules;
- :class:`LatticeEvidence` (h4): per channel the occupancy of a spall's line lattice
  (``h·BPFI + l·f_s``, ``2h·BSF + k·FTF``) over many harmonics, measured at the predicted
  lines (not from the strongest peaks of one channel), the machine's own lines left out.

Frequencies are in Hz, amplitudes in the unit of the record, levels in dB re the local floor.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from fault_analyzer_node.families import Family, Line
from fault_analyzer_node.peaks import floor_prefix_length, noise_floor
from fault_analyzer_node.spectra import Spectrum
from rotorcm.bearings import BearingGeometry
from rotorcm.signals import Quantity

__all__ = [
    "BaselineDelta",
    "CombEvidence",
    "EvidenceFamily",
    "JournalEvidence",
    "LatticeEvidence",
    "LatticeFamily",
    "LineKind",
    "LineLevel",
    "PeakEvidence",
    "baseline_deltas",
    "comb_evidence",
    "line_kind",
    "nonsynchronous_line_share",
    "spall_lattice_evidence",
]


class LineKind(Enum):
    """Kinematic kind of a labelled peak (docs/model.md §4)."""

    UNLABELLED = "unlabelled"
    SHAFT_HARMONIC = "shaft harmonic nX"
    SUBHARMONIC = "subharmonic"
    VC_HARMONIC = "VC harmonic qVC"
    TORUS = "unbalance torus qVC ± mX"
    BPFI = "BPFI"
    BPFI_SIDEBAND = "BPFI ± mX"
    BALL = "ball hBSF"
    BALL_SIDEBAND = "ball hBSF ± FTF"
    FTF = "cage FTF"


def line_kind(line: Line | None) -> LineKind:
    """The :class:`LineKind` of a matched kinematic line (``UNLABELLED`` for None)."""
    if line is None:
        return LineKind.UNLABELLED
    if line.family is Family.SIDEBAND:
        return {Family.VC: LineKind.TORUS, Family.BPFI: LineKind.BPFI_SIDEBAND,
                Family.BALL: LineKind.BALL_SIDEBAND}.get(line.carrier or Family.SIDEBAND,
                                                         LineKind.UNLABELLED)
    return {Family.SHAFT: LineKind.SHAFT_HARMONIC, Family.SUBHARMONIC: LineKind.SUBHARMONIC,
            Family.VC: LineKind.VC_HARMONIC, Family.BPFI: LineKind.BPFI,
            Family.BALL: LineKind.BALL, Family.FTF: LineKind.FTF}.get(line.family,
                                                                      LineKind.UNLABELLED)


class EvidenceFamily(Enum):
    """Kinematic line families measured per channel (:func:`comb_evidence`)."""

    SHAFT_HARMONICS = "1X and harmonics n·f_s"
    SUBHARMONICS = "sub-harmonics f_s/2, f_s/3, 3f_s/2"
    VC_HARMONICS = "VC harmonics q·f_vc"
    TORUS = "torus orders q·f_vc ± m·f_s"
    BPFO = "BPFO comb h·BPFO"
    BPFI = "BPFI comb h·BPFI ± m·f_s"
    BALL = "ball comb 2h·BSF ± FTF"
    FTF = "cage comb h·FTF"
    WHIRL = "whirl band"


@dataclass(frozen=True, slots=True)
class LineLevel:
    """One predicted line of a family on one channel.

    Attributes
    ----------
    order : int
        Harmonic number (n, q or h).
    side : int
        Sideband order (m of ``± m·f_s``, or ± 1 of ``± FTF``); 0 for a carrier.
    freq_hz : float
        Predicted frequency (Hz).
    amplitude : float
        Largest amplitude within the matching tolerance (unit of the record).
    level_db : float
        ``20 log10(amplitude / floor)`` (dB): the line's level against the local floor.
    present : bool
        The level reaches the detection limit (``min_peak_snr`` × floor).
    """

    order: int
    side: int
    freq_hz: float
    amplitude: float
    level_db: float
    present: bool


@dataclass(frozen=True, slots=True)
class CombEvidence:
    """One kinematic family on one channel of one quantity.

    Attributes
    ----------
    family : EvidenceFamily
    channel : str
    quantity : Quantity
    lines : tuple of LineLevel
        Every predicted member below the analysis limit, present or not.
    """

    family: EvidenceFamily
    channel: str
    quantity: Quantity
    lines: tuple[LineLevel, ...]

    @property
    def present(self) -> int:
        """Number of members above the detection limit."""
        return sum(ln.present for ln in self.lines)

    @property
    def best_level_db(self) -> float:
        """Level of the strongest member re floor (dB; −inf for an empty family)."""
        return max((ln.level_db for ln in self.lines), default=-math.inf)

    @property
    def harmonic_decay_db(self) -> float | None:
        """Least-squares slope of the present carrier members' amplitude ``20 log10 A`` over
        the harmonic number (dB per harmonic; negative = decaying); None with fewer than two
        carriers present."""
        pts = [(ln.order, 20 * math.log10(ln.amplitude)) for ln in self.lines
               if ln.side == 0 and ln.present]
        if len(pts) < 2:
            return None
        o = np.array([p[0] for p in pts], dtype=float)
        lv = np.array([p[1] for p in pts])
        if np.ptp(o) == 0:
            return None
        return float(np.polyfit(o, lv, 1)[0])


@dataclass(frozen=True, slots=True)
class JournalEvidence:
    """The journal excursion from the housing centre against the nominal gap.

    Attributes
    ----------
    excursion_m : float
        99 % quantile of the journal's distance from the housing centre (m).
    nominal_gap_m : float
        Nominal radial gap γ0 (m).
    hertz_deflection_m : float or None
        Hertz deflection under the known bearing load (m); None = load unknown.
    """

    excursion_m: float
    nominal_gap_m: float
    hertz_deflection_m: float | None = None

    @property
    def gap_m(self) -> float:
        """The measured gap: the excursion less the Hertz deflection when known (m)."""
        return self.excursion_m - (self.hertz_deflection_m or 0.0)

    @property
    def ratio(self) -> float:
        """``gap_m / nominal_gap_m`` (–)."""
        return self.gap_m / self.nominal_gap_m


@dataclass(frozen=True, slots=True)
class BaselineDelta:
    """Change of one VC harmonic on one channel against the healthy baseline.

    Attributes
    ----------
    channel : str
    q : int
        VC harmonic.
    delta_db : float
        ``20 log10(A / A_baseline)`` (dB).
    added : float
        ``A − A_baseline`` (unit of the record).
    """

    channel: str
    q: int
    delta_db: float
    added: float


def baseline_deltas(levels: Mapping[str, Mapping[int, float]],
                    baseline: Mapping[str, Mapping[int, float]]) -> tuple[BaselineDelta, ...]:
    """Per-harmonic deltas of the VC lines found in both records (channel, q order)."""
    return tuple(BaselineDelta(c, q, 20 * math.log10(a / baseline[c][q]), a - baseline[c][q])
                 for c in levels if c in baseline
                 for q, a in sorted(levels[c].items()) if q in baseline[c])


def _family_lines(family: EvidenceFamily, shaft_hz: float, vc_hz: float,
                  bearing: BearingGeometry, whirl_band_x: tuple[float, float],
                  n_harmonics: int) -> list[tuple[int, int, float]]:
    """``(order, side, frequency)`` of the members of one family (Hz)."""
    fr = bearing.frequencies(shaft_hz)
    scale = vc_hz / fr.vc_hz
    nh = n_harmonics
    if family is EvidenceFamily.SHAFT_HARMONICS:
        return [(n, 0, n * shaft_hz) for n in range(1, 2 * nh + 1)]
    if family is EvidenceFamily.SUBHARMONICS:
        return [(1, -2, shaft_hz / 2), (1, -3, shaft_hz / 3), (3, -2, 1.5 * shaft_hz)]
    if family in (EvidenceFamily.VC_HARMONICS, EvidenceFamily.BPFO):
        return [(q, 0, q * vc_hz) for q in range(1, nh + 1)]
    if family is EvidenceFamily.TORUS:
        return [(q, s * m, abs(q * vc_hz + s * m * shaft_hz)) for q in range(1, nh + 1)
                for m in (1, 2, 3) for s in (-1, 1)]
    if family is EvidenceFamily.BPFI:
        return [(h, s, h * fr.bpfi_hz * scale + s * shaft_hz) for h in range(1, nh + 1)
                for s in (-1, 0, 1)]
    if family is EvidenceFamily.BALL:
        return [(2 * h, s, 2 * h * fr.bsf_hz * scale + s * fr.ftf_hz * scale)
                for h in range(1, nh + 1) for s in (-1, 0, 1)]
    if family is EvidenceFamily.FTF:
        return [(h, 0, h * fr.ftf_hz * scale) for h in range(1, nh + 1)]
    lo, hi = whirl_band_x
    return [(0, 0, 0.5 * (lo + hi) * shaft_hz)]


def comb_evidence(
    spectrum: Spectrum,
    channel_names: Sequence[str],
    quantity: Quantity,
    *,
    shaft_hz: float,
    vc_hz: float,
    bearing: BearingGeometry,
    floor_width_bins: int,
    min_snr: float,
    fmax_hz: float,
    whirl_band_x: tuple[float, float],
    n_harmonics: int = 4,
    tol_bins: int = 1,
) -> tuple[CombEvidence, ...]:
    """Every :class:`EvidenceFamily` on every channel of an amplitude spectrum.

    Each member's amplitude is the largest bin within ``tol_bins`` of its frequency (the
    whole band for the whirl); its level is taken against the moving-median floor of
    :func:`~fault_analyzer_node.peaks.find_peaks` at that bin, and it is *present* from
    ``min_snr`` × floor on. ``vc_hz`` is the measured VC frequency when a VC line was found
    (the bearing lines are scaled by it: the cage speed fixes them all), else the kinematic
    one. Members above ``fmax_hz`` or the Nyquist frequency are left out.
    """
    a = np.asarray(spectrum.amplitude, dtype=np.float64).reshape(len(channel_names), -1)
    res = float(spectrum.resolution)
    n = a.shape[1]
    k_top = min(n - 1, int(fmax_hz / res) + 1)
    floor = noise_floor(a[:, :floor_prefix_length(n, k_top + tol_bins + 1, floor_width_bins)],
                        width_bins=floor_width_bins)
    floor = np.maximum(floor, 1e-300)
    limit_db = 20 * math.log10(min_snr)
    out = []
    for fam in EvidenceFamily:
        members = [(o, s, f) for o, s, f in _family_lines(fam, shaft_hz, vc_hz, bearing,
                                                           whirl_band_x, n_harmonics)
                   if 0 < f <= fmax_hz and round(f / res) + tol_bins < floor.shape[1]]
        if fam is EvidenceFamily.WHIRL:
            lo_b = max(1, math.ceil(whirl_band_x[0] * shaft_hz / res))
            hi_b = min(floor.shape[1] - 1, int(whirl_band_x[1] * shaft_hz / res))
            spans = [(lo_b, hi_b)] if hi_b >= lo_b else []
            members = members if spans else []
        else:
            spans = [(max(1, round(f / res) - tol_bins), round(f / res) + tol_bins)
                     for _, _, f in members]
        for r, ch in enumerate(channel_names):
            lines = []
            for (o, s, f), (lo, hi) in zip(members, spans, strict=True):
                k = lo + int(np.argmax(a[r, lo:hi + 1]))
                amp = float(a[r, k])
                lv = 20 * math.log10(max(amp, 1e-300) / floor[r, k])
                lines.append(LineLevel(o, s, float(k * res if fam is EvidenceFamily.WHIRL
                                                   else f), amp, lv, lv >= limit_db))
            out.append(CombEvidence(fam, ch, quantity, tuple(lines)))
    return tuple(out)


def nonsynchronous_line_share(
    spectrum: Spectrum,
    n_channels: int,
    *,
    shaft_hz: float,
    vc_hz: float,
    floor_width_bins: int,
    min_snr: float,
    fmax_hz: float,
    torus_max_m: int,
    slip: float,
) -> np.ndarray:
    """Per channel, the share of the line energy a bearing fault can own (h3, two-fault runs).

    The lines of a channel are the local maxima of its amplitude spectrum at or above
    ``min_snr`` × the moving-median floor of :func:`~fault_analyzer_node.peaks.find_peaks`,
    below ``fmax_hz``. An unbalance owns the shaft harmonics ``n·f_s`` and, with the healthy
    bearing's VC response, the torus ``|q·f_vc ± m·f_s|``, ``|m| ≤ torus_max_m`` (q ≥ 0,
    m = 0 the VC harmonics; docs/model.md §4.2); every other line (the BPFO / BPFI / ball /
    cage families, the inner-race orders ``|q·f_vc − N·f_s|``, N > ``torus_max_m``) is
    kinematically a bearing fault's. The share is Σ A² of those lines over Σ A² of all lines
    (0 for a channel without lines). ``vc_hz`` is the kinematic VC frequency: each channel's
    own VC line (the largest line within ``slip`` of it) scales the torus, matched within
    one bin; without one the torus is matched within one bin plus the slip band.

    A large unbalance makes the channel of largest RMS the one of largest 1X (the disc): the
    channel whose lines a bearing fault holds most of is the one that judges it, the others
    seeing it under the 1X-dominated spectrum (Randall & Antoni 2011 §3.1: remove the
    discrete synchronous part before judging the bearing).
    """
    a = np.asarray(spectrum.amplitude, dtype=np.float64).reshape(n_channels, -1)
    res = float(spectrum.resolution)
    n = a.shape[1]
    k_top = min(n - 1, int(fmax_hz / res) + 1)
    if k_top < 3 or shaft_hz <= 0 or vc_hz <= 0:
        return np.zeros(n_channels)
    floor = noise_floor(a[:, :floor_prefix_length(n, k_top + 2, floor_width_bins)],
                        width_bins=floor_width_bins)[:, :k_top]
    seg = a[:, :k_top]
    is_line = np.zeros_like(seg, dtype=bool)
    is_line[:, 1:-1] = ((seg[:, 1:-1] > seg[:, :-2]) & (seg[:, 1:-1] >= seg[:, 2:])
                        & (seg[:, 1:-1] >= min_snr * floor[:, 1:-1]))
    f = np.arange(k_top) * res
    out = np.zeros(n_channels)
    for r in range(n_channels):
        k = np.flatnonzero(is_line[r])
        if k.size == 0:
            continue
        fk = f[k]
        # the channel's own VC line fixes the cage speed (matched within a bin)
        near_vc = np.abs(fk - vc_hz) <= slip * vc_hz + res
        if near_vc.any():
            f_vc = float(fk[near_vc][np.argmax(seg[r, k[near_vc]])])
            slip_r = 0.0
        else:
            f_vc, slip_r = vc_hz, slip
        q_max = int((fk.max() + torus_max_m * shaft_hz) / f_vc) + 1
        torus = _torus_hz(f_vc, shaft_hz, q_max, torus_max_m).ravel()
        tol_t = res + slip_r * np.repeat(np.arange(q_max + 1) * f_vc, 2 * torus_max_m + 1)
        d_t = np.min(np.abs(fk[:, None] - torus[None, :]) - tol_t[None, :], axis=1)
        harm = np.abs(fk - np.round(fk / shaft_hz) * shaft_hz) <= res
        own = ~(harm | (d_t <= 0))
        e = seg[r, k] ** 2
        out[r] = float(e[own].sum() / e.sum())
    return out


@dataclass(frozen=True, slots=True)
class PeakEvidence:
    """The strong peaks of the analysis channel, attributed to the kinematic families.

    Built by :func:`~fault_analyzer_node.rules.peak_evidence`; the fields are what the
    distributed-fault rules read.

    Attributes
    ----------
    strong : tuple of LabelledPeak
        Peaks at or above ``min_peak_snr`` and within the dynamic range.
    total : float
        Σ A² of ``strong``.
    a1x : float
        Amplitude of the 1X line (0 = none).
    snr_1x : float
        SNR of the 1X line (0 = none).
    a_vc : float
        Amplitude of the VC line (0 = below the detection limit: an absence).
    f_vc, f_cage, f_bsf : float
        VC, cage and ball-spin frequencies, scaled by the measured VC line (Hz).
    tol_hz : float
        Matching tolerance of the VC-scaled line sets (Hz).
    slip_tol : float
        Relative slip tolerance (0 when a VC line fixed the cage speed).
    vc : tuple
        The VC harmonics among ``strong``.
    subharmonics : tuple
        The sub-harmonic lines among ``strong``.
    torus : tuple
        1X and the lines ``q·f_vc ± m·f_s`` labelled as such.
    explained : tuple
        Lines a shaft harmonic, a VC harmonic, the healthy baseline or (with a 1X line) the
        unbalance torus ``|q f_vc ± m f_s|`` (m ≤ 3) explains: no bearing-fault evidence.
    baseline_kept : int
        How many of ``explained`` the healthy baseline already had.
    vc_measured : bool
        A VC line was found: ``f_vc`` is measured and the line sets are matched within
        ``tol_hz`` (no slip band).
    band_hz : float
        Upper end of the analysed band (Hz): the families are predicted up to it.
    """

    strong: tuple = ()
    total: float = 0.0
    a1x: float = 0.0
    snr_1x: float = 0.0
    a_vc: float = 0.0
    f_vc: float = 0.0
    f_cage: float = 0.0
    f_bsf: float = 0.0
    tol_hz: float = 0.0
    slip_tol: float = 0.0
    vc: tuple = ()
    subharmonics: tuple = ()
    torus: tuple = ()
    explained: tuple = field(default=(), repr=False)
    baseline_kept: int = 0
    vc_measured: bool = False
    band_hz: float = 0.0


class LatticeFamily(Enum):
    """The line lattices of a localized defect (h4, :func:`spall_lattice_evidence`)."""

    INNER = "inner-race spall lattice h·BPFI + l·f_s"
    BALL = "ball spall comb 2h·BSF + k·FTF"


@dataclass(frozen=True, slots=True)
class LatticeEvidence:
    """Which harmonics of a spall's defect rate carry lines on one channel (h4).

    A spall is a point defect met once per defect period, entered and left with a force step:
    its force is a pulse train whose Fourier series falls only as 1/h, so the response holds
    *many consecutive* harmonics of the defect rate, each with the sidebands of the load zone
    (``± l·f_s`` for the rotating inner ring, ``± k·FTF`` for a ball orbiting with the cage).
    A waviness raises only the lines its order selects, and a healthy machine none off its
    own lines (shaft harmonics, VC harmonics, the unbalance torus), which are left out.

    Attributes
    ----------
    family : LatticeFamily
    channel : str
    quantity : Quantity
    sides : tuple of tuple of int
        Per harmonic h = 1 … ``len(sides)`` (those below the band limit): the sideband orders
        (l or k) whose line is present, i.e. at or above ``min_snr`` × the local floor, within
        the dynamic range of the channel, and not one of the machine's own lines.
    best_level_db : float
        Level of the strongest present member re its floor (dB; −inf when none).
    null_sides : tuple of tuple of int
        The same for the *null lattice*, every member shifted by half its sideband spacing
        (``f_s/2``, ``FTF/2``): no defect puts lines there, so its breadth
        (:attr:`null_breadth`) is what the record's other lines fill by coincidence (a dense
        line spectrum, e.g. an outer spall swept by a large unbalance's rotating load).
    """

    family: LatticeFamily
    channel: str
    quantity: Quantity
    sides: tuple[tuple[int, ...], ...]
    best_level_db: float = -math.inf
    null_sides: tuple[tuple[int, ...], ...] = ()

    def _occupied(self, sides: tuple[tuple[int, ...], ...]) -> tuple[int, ...]:
        if self.family is LatticeFamily.INNER:
            return tuple(h for h, s in enumerate(sides, 1) if any(x + 1 in s for x in s))
        return tuple(h for h, s in enumerate(sides, 1) if s)

    def _breadth(self, sides: tuple[tuple[int, ...], ...]) -> int:
        occ = self._occupied(sides)
        if self.family is LatticeFamily.INNER:
            return len(occ)
        n = 0
        while n + 1 in occ:
            n += 1
        return n

    @property
    def occupied(self) -> tuple[int, ...]:
        """The harmonics h occupied: inner race, two consecutive orders ``l, l + 1`` present
        (a point of the ring holds every wave order ``h·Nb + l``; one waviness order only
        its multiples); ball, any cage sideband present."""
        return self._occupied(self.sides)

    @property
    def breadth(self) -> int:
        """Harmonics the lattice occupies: inner race, the number of occupied harmonics; ball,
        the run of consecutive occupied harmonics from 2·BSF (the pulse train's fundamental;
        a wavy ball of order N ≥ 4 leaves 2·BSF empty, one of order 2 reaches 4 or 6·BSF)."""
        return self._breadth(self.sides)

    @property
    def null_breadth(self) -> int:
        """:attr:`breadth` of the null lattice (members shifted by half a sideband spacing)."""
        return self._breadth(self.null_sides)


def _torus_hz(vc_hz: float, shaft_hz: float, q_max: int, torus_max_m: int) -> np.ndarray:
    """The unbalance torus ``|q·f_vc + m·f_s|`` (Hz), shape (q_max + 1, 2·torus_max_m + 1):
    q = 0 … ``q_max`` (m = 0: the VC harmonics; q = 0: the shaft's), |m| ≤ ``torus_max_m``
    (docs/model.md §4.2)."""
    q = np.arange(0, int(q_max) + 1)
    m = np.arange(-torus_max_m, torus_max_m + 1)
    return np.abs(q[:, None] * vc_hz + m[None, :] * shaft_hz)


def _machine_lines_hz(shaft_hz: float, vc_hz: float, top_hz: float, torus_max_m: int
                      ) -> np.ndarray:
    """The machine's own lines up to ``top_hz``: shaft harmonics ``n·f_s``, VC harmonics and
    the unbalance torus ``|q·f_vc ± m·f_s|``, m ≤ ``torus_max_m`` (Hz)."""
    torus = _torus_hz(vc_hz, shaft_hz, int(top_hz / vc_hz) + 1 if vc_hz > 0 else 0,
                      torus_max_m).ravel()
    shaft = np.arange(1, int(top_hz / shaft_hz) + 2) * shaft_hz
    return np.unique(np.concatenate([torus, shaft]))


def spall_lattice_evidence(
    spectrum: Spectrum,
    channel_names: Sequence[str],
    quantity: Quantity,
    *,
    shaft_hz: float,
    vc_hz: float,
    bearing: BearingGeometry,
    floor_width_bins: int,
    min_snr: float,
    dynamic_range_db: float,
    harmonics: int,
    inner_sidebands: int,
    ball_sidebands: int,
    torus_max_m: int,
    tol_bins: int = 1,
) -> tuple[LatticeEvidence, ...]:
    """The inner-race and ball spall lattices on every channel of an amplitude spectrum (h4).

    Members: ``h·BPFI + l·f_s`` (|l| ≤ ``inner_sidebands``) and ``2h·BSF + k·FTF``
    (|k| ≤ ``ball_sidebands``) for h = 1 … ``harmonics``, the bearing frequencies scaled by
    the measured VC frequency ``vc_hz`` (the cage speed fixes them all), up to the Nyquist
    frequency less the tolerance. A member is present where the largest bin within
    ``tol_bins`` of it reaches ``min_snr`` × the moving-median floor and lies within
    ``dynamic_range_db`` of the channel's strongest bin (the numerical floor of a noise-free
    record is no line), and it is no line of the machine itself: a shaft harmonic, a VC
    harmonic or a torus line ``|q·f_vc ± m·f_s|`` (m ≤ ``torus_max_m``) within
    ``tol_bins + 1`` bins (the bin searched lies up to ``tol_bins + ½`` bins from the
    member, the line up to ½ bin from its bin). Measured on every channel because a
    spall's lines are strongest on the probes next to its bearing, while the analysis
    channel (largest RMS) is often the disc.
    """
    a = np.asarray(spectrum.amplitude, dtype=np.float64).reshape(len(channel_names), -1)
    res = float(spectrum.resolution)
    n = a.shape[1]
    fr = bearing.frequencies(shaft_hz)
    scale = vc_hz / fr.vc_hz if fr.vc_hz > 0 else 1.0
    h = np.arange(1, harmonics + 1)
    fams = {
        LatticeFamily.INNER: (fr.bpfi_hz * scale, shaft_hz, inner_sidebands),
        LatticeFamily.BALL: (2 * fr.bsf_hz * scale, fr.ftf_hz * scale, ball_sidebands),
    }
    top = (n - 1 - tol_bins) * res
    own = _machine_lines_hz(shaft_hz, vc_hz, top, torus_max_m)
    floor = np.maximum(noise_floor(a, width_bins=floor_width_bins), 1e-300)
    limit = min_snr
    a_min = a.max(axis=1, keepdims=True) * 10 ** (-dynamic_range_db / 20)
    out = []
    offs = np.arange(-tol_bins, tol_bins + 1)

    def present_at(f: np.ndarray, r: int) -> tuple[np.ndarray, np.ndarray]:
        """Presence and level (dB) of the members ``f`` (Hz) on channel row ``r``."""
        valid = (f > 0) & (f <= top)
        if own.size:  # the machine's own lines are no defect evidence
            idx = np.clip(np.searchsorted(own, f), 1, own.size - 1)
            d_own = np.minimum(np.abs(own[idx] - f), np.abs(own[idx - 1] - f))
            valid &= d_own > (tol_bins + 1) * res
        kk = np.clip(np.round(f / res).astype(int), tol_bins, n - 1 - tol_bins)[..., None] + offs
        j = np.argmax(a[r][kk], axis=-1)
        kb = np.take_along_axis(kk, j[..., None], axis=-1)[..., 0]
        amp = a[r][kb]
        lv = 20 * np.log10(np.maximum(amp, 1e-300) / floor[r][kb])
        return valid & (amp >= limit * floor[r][kb]) & (amp >= a_min[r, 0]), lv

    for fam, (rate, side_hz, n_side) in fams.items():
        sides = np.arange(-n_side, n_side + 1)
        f = h[:, None] * rate + sides[None, :] * side_hz  # (harmonic, side)
        n_h = int(np.max(np.nonzero((h * rate + side_hz * n_side) <= top)[0], initial=-1)) + 1
        for r, ch in enumerate(channel_names):
            present, lv = present_at(f, r)
            null, _ = present_at(f + 0.5 * side_hz, r)
            per_h = tuple(tuple(int(s) for s in sides[present[i]]) for i in range(n_h))
            null_h = tuple(tuple(int(s) for s in sides[null[i]]) for i in range(n_h))
            best = float(lv[present].max()) if present.any() else -math.inf
            out.append(LatticeEvidence(fam, ch, quantity, per_h, best, null_h))
    return tuple(out)
