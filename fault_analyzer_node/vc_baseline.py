"""VC harmonics of every channel against a healthy baseline (outer-race waviness).

A waviness of the fixed outer race adds no new line: the forcing stays ``T_vc``-periodic and
only the amplitudes of the ``q·f_vc`` harmonics change (docs/model.md §4.2, §8 check 15). The
change is
looked for on **every** channel, not only on the loudest one. Under a fixed radial load the
VC response of a perfect bearing is nearly line-polarised (JIS 6306 rotor at 1500 rpm:
``|Y|/|X| = 0.03`` at ``f_vc`` on the disc). The waviness force of order ``N = q·Nb ± 1``
rotates at ``q·f_vc`` and so drives both directions: the quiet axis rises by about 20 dB
while the loud one changes by less than 1 dB (Yhland's families; Harsha, *J. Sound Vib.* 289
(2006) 360–381, for the ball-bearing rotor).

:func:`vc_harmonic_levels` measures the ``q·f_vc`` lines of each channel: the local maximum
within the search half-width, refined with :func:`~fault_analyzer_node.peaks.refine_peaks`,
above ``min_snr`` × the moving-median floor and within the channel's dynamic range.
:class:`VcBaseline` keeps the levels of a healthy run, and :func:`outer_waviness_hypothesis`
scores the largest rise. A line missing from either record is not compared, since its
level is unknown.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from fault_analyzer_node.classify import ClassifierThresholds, FaultType, Hypothesis, confidence
from fault_analyzer_node.peaks import floor_prefix_length, noise_floor, refine_peaks
from fault_analyzer_node.position import ChannelStatics
from fault_analyzer_node.spectra import Spectrum
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity
from rotorcm.validation import check_range

__all__ = ["VcBaseline", "outer_waviness_hypothesis", "vc_harmonic_levels"]

#: levels are ``{channel: {q: amplitude}}`` (amplitude in the unit of the record)
Levels = Mapping[str, Mapping[int, float]]


@dataclass(frozen=True, slots=True)
class VcBaseline:
    """VC-harmonic levels of a healthy run, the reference for outer-race waviness.

    Attributes
    ----------
    shaft_hz : float
        Shaft speed of the baseline run (Hz). VC amplitudes depend on speed through the
        rotor's resonances, so the baseline only holds near this speed.
    quantity : Quantity
        Measured quantity of the levels.
    levels : mapping
        ``{channel: {q: amplitude}}`` of the ``q·f_vc`` lines (unit of the record).
    source : str
        Where the baseline came from (e.g. the bag path), for the evidence text.
    lines : tuple of (order, amplitude)
        The labelled amplitude-spectrum peaks of the healthy run's analysis channel, as
        shaft orders (–) and amplitudes (unit of the record): a line the healthy machine
        already had, not raised by 6 dB, is no fault evidence for the waviness rules.
    channel : str
        The analysis channel of ``lines``.
    envelope_db : mapping
        ``{view: {fault type: family energy (dB)}}`` of the squared envelope spectra of an
        acceleration record of the healthy run: a localized defect must raise its family
        over the healthy machine's, whose ball passages through the load zone already put
        impulses at BPFO = f_vc.
    statics : mapping
        ``{channel: ChannelStatics}`` mean and AC RMS of the healthy run's displacement
        channels (:mod:`~fault_analyzer_node.position`): the journals' static position, the
        reference of their sink along the load (excessive clearance).
    """

    shaft_hz: float
    quantity: Quantity
    levels: Levels = field(repr=False)
    source: str = ""
    lines: tuple[tuple[float, float], ...] = field(default=(), repr=False)
    channel: str = ""
    envelope_db: Mapping[str, Mapping[str, float]] = field(default_factory=dict, repr=False)
    statics: Mapping[str, ChannelStatics] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        check_range("baseline shaft_hz", self.shaft_hz, 0.0, 1e5, lo_open=True)
        if not isinstance(self.quantity, Quantity):
            raise ParameterError("baseline quantity", self.quantity,
                                 ", ".join(q.name for q in Quantity))
        for ch, by_q in self.levels.items():
            for q, a in by_q.items():
                if not (isinstance(q, int) and q >= 1 and math.isfinite(a) and a > 0):
                    raise ParameterError(f"baseline level {ch}[{q}]", a,
                                         "harmonic q ≥ 1 with a finite amplitude > 0")
        if not self.levels and not self.envelope_db:
            raise ParameterError("baseline levels", dict(self.levels),
                                 "the VC harmonics of at least one channel (a rolling "
                                 "bearing's run; a channel may show no VC line) or "
                                 "envelope family energies")

    @property
    def has_vc_lines(self) -> bool:
        """True when some channel of the baseline shows a VC harmonic. A healthy run whose
        VC lines lie below the sensor noise has none: its levels cannot be compared (the
        record is analysed without them, with a note), its other references still serve."""
        return any(self.levels.values())

    def speed_deviation(self, shaft_hz: float) -> float:
        """Relative difference of ``shaft_hz`` (Hz) from the baseline's speed (–)."""
        return abs(shaft_hz - self.shaft_hz) / self.shaft_hz

    def serves(self, quantity: Quantity, shaft_hz: float, speed_tol: float) -> bool:
        """True when the baseline describes a record of ``quantity`` at ``shaft_hz`` (Hz):
        same quantity, speed within ``speed_tol``."""
        return self.quantity is quantity and self.speed_deviation(shaft_hz) <= speed_tol

    @classmethod
    def from_diagnosis(cls, diagnosis, *, source: str = "") -> VcBaseline:
        """Baseline from the :class:`~fault_analyzer_node.analysis.Diagnosis` of a healthy run.

        A rolling-bearing run whose channels show no VC line (below the sensor noise) still
        makes a baseline, without levels (:attr:`has_vc_lines` False): the analysis then
        compares no VC level and says so in a note.

        Raises
        ------
        ParameterError
            The diagnosis measured no VC harmonic on any channel (a fluid-film bearing).
        """
        f_s = diagnosis.shaft_hz
        lines = tuple((float(p["freq_hz"]) / f_s, float(p["amplitude"]))
                      for p in diagnosis.peaks if p.get("spectrum") == "amplitude"
                      and p.get("channel") == diagnosis.channel)
        return cls(shaft_hz=f_s, quantity=diagnosis.quantity,
                   levels={c: dict(v) for c, v in diagnosis.vc_levels.items()}, source=source,
                   lines=lines, channel=diagnosis.channel,
                   envelope_db={v: dict(e) for v, e in diagnosis.envelope_db.items()},
                   statics=dict(getattr(diagnosis, "statics", {})))


def vc_harmonic_levels(
    spectrum: Spectrum,
    channel_names: Sequence[str],
    vc_hz: float,
    *,
    n_harmonics: int,
    measured: bool,
    slip: float,
    floor_width_bins: int,
    min_snr: float,
    dynamic_range_db: float,
    fmax_hz: float,
) -> dict[str, dict[int, float]]:
    """``{channel: {q: amplitude}}`` of the ``q·vc_hz`` lines, q = 1 … ``n_harmonics``.

    The line is the largest bin within ``±h`` bins of ``q·vc_hz`` (h = 1 when ``vc_hz`` was
    measured, else the slip band ``slip·q·vc_hz``), a local maximum, at least ``min_snr``
    × the moving-median floor over ``floor_width_bins`` bins
    (:func:`~fault_analyzer_node.peaks.noise_floor`, as in
    :func:`~fault_analyzer_node.peaks.find_peaks`) and at most
    ``dynamic_range_db`` below the strongest bin of the channel below ``fmax_hz``.
    """
    a = np.asarray(spectrum.amplitude, dtype=np.float64).reshape(len(channel_names), -1)
    freq = np.asarray(spectrum.freq, dtype=np.float64)
    res = float(spectrum.resolution)
    n = a.shape[1]
    k_top = min(n, int(fmax_hz / res) + 1)
    a_min = a[:, 1:k_top].max(axis=1) * 10 ** (-dynamic_range_db / 20)
    h_max = 1 if measured else max(1, math.ceil(slip * fmax_hz / res))
    # the moving-median floor of find_peaks, on the bins searched only
    floor = noise_floor(a[:, :floor_prefix_length(n, k_top + h_max + 1, floor_width_bins)],
                        width_bins=floor_width_bins)
    out: dict[str, dict[int, float]] = {c: {} for c in channel_names}
    rows = np.arange(a.shape[0])
    for q in range(1, n_harmonics + 1):
        fq = q * vc_hz
        k0 = round(fq / res)
        h = 1 if measured else max(1, math.ceil(slip * fq / res))
        lo, hi = max(1, k0 - h), min(n - 2, k0 + h)
        if lo > hi or fq > fmax_hz:
            break
        k = lo + np.argmax(a[:, lo:hi + 1], axis=1)
        is_max = (a[rows, k] > a[rows, k - 1]) & (a[rows, k] >= a[rows, k + 1])
        for r in np.flatnonzero(is_max):
            _, amp = refine_peaks(a[r], freq, k[r:r + 1], spectrum.window, res)
            if amp[0] >= max(a_min[r], min_snr * floor[r, k[r]]):
                out[channel_names[int(r)]][q] = float(amp[0])
    return out


def _name(q: int) -> str:
    return "VC" if q == 1 else f"{q}VC"


def outer_waviness_hypothesis(
    levels: Levels,
    baseline: VcBaseline,
    *,
    shaft_hz: float,
    quantity: Quantity,
    n_balls: int,
    th: ClassifierThresholds,
    speed_tol: float,
) -> tuple[Hypothesis | None, str | None]:
    """Outer-race waviness from the largest rise of a VC harmonic over the baseline.

    The rise is ``20 log10(A/A_baseline)`` per channel and harmonic, for lines present in
    both records. From ``th.baseline_rise_db`` on (6 dB, a doubling), confidence
    ``confidence(rise − th.baseline_rise_db + 3, rise)`` and severity ``rise/40 dB``. The
    evidence names the channel, the harmonic and the wave orders ``N = q·Nb ± 1`` that raise
    ``q·f_vc`` most.

    Returns
    -------
    (Hypothesis or None, note or None)
        The note tells why the baseline was not used: another quantity, another speed
        (relative difference above ``speed_tol``), no channel in common, or no VC line in
        the baseline.
    """
    if baseline.quantity is not quantity:
        return None, (f"baseline not used: it is {baseline.quantity.name.lower()}, the record "
                      f"{quantity.name.lower()}")
    dev = baseline.speed_deviation(shaft_hz)
    if dev > speed_tol:
        return None, (f"baseline not used: taken at {60 * baseline.shaft_hz:.0f} rpm, the "
                      f"record runs at {60 * shaft_hz:.0f} rpm ({100 * dev:.1f} % off, "
                      f"tolerance {100 * speed_tol:g} %)")
    if not baseline.has_vc_lines:
        src = f" ({baseline.source})" if baseline.source else ""
        return None, (f"baseline has no VC line{src}: levels compared without it (no "
                      "outer-race waviness judged against the baseline)")
    common = [c for c in levels if c in baseline.levels]
    if not common:
        return None, ("baseline not used: no channel in common (baseline "
                      f"{', '.join(baseline.levels)})")
    rises = [(20 * math.log10(a / baseline.levels[c][q]), c, q)
             for c in common for q, a in levels[c].items() if q in baseline.levels[c]]
    if not rises:
        return None, None
    rise = max(rises)[0]
    if rise < th.baseline_rise_db:
        return None, None
    per_q: dict[int, tuple[float, str]] = {}
    for r, c, k in rises:
        per_q[k] = max(per_q.get(k, (-math.inf, "")), (r, c))
    # the order: the harmonic given the most added amplitude (a small baseline line can rise
    # more in dB); N = q·Nb ± 1 raises q·f_vc most (docs/model.md §4 table, Yhland)
    q_add = max(((levels[c][k] - baseline.levels[c][k], k) for _, c, k in rises))[1]
    src = f" ({baseline.source})" if baseline.source else ""
    hyp = Hypothesis(
        FaultType.OUTER_RACE_WAVINESS,
        confidence(rise - th.baseline_rise_db + 3.0, rise, th),
        min(1.0, rise / 40.0),
        f"VC harmonics over the healthy baseline{src}, largest rise per harmonic: "
        + ", ".join(f"{_name(k)} {r:+.1f} dB ({c})" for k, (r, c) in sorted(per_q.items()))
        + f" (alarm {th.baseline_rise_db:g} dB; outer waviness makes no new line, "
          "docs/model.md §4.2); "
          f"most amplitude added at {_name(q_add)}: wave order N = {q_add * n_balls - 1} or "
          f"{q_add * n_balls + 1} likeliest (N = q·Nb ± 1 raises q·f_vc most)")
    return hyp, None
