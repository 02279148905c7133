"""Radial gap of a ball bearing from the measured journal excursion (no rclpy).

A journal in a bearing of radial gap γ reaches ``γ + δ(W)``, δ the Hertz deflection of the
most loaded ball under the bearing load W (docs/model.md §1.3): the balls at angles
``θ_j = 2πj/Nb`` from the load direction carry ``Kb·max(r cos θ_j − γ, 0)^{3/2}``, and the
journal settles at the ``r`` where their sum along the load equals W. With W known (the
rotor's weight share plus the unbalance force, both from the rotor model and the measured
eccentricity) the gap follows from the excursion ``r99`` as ``γ_eff = r99 − δ(W)``; without
W only ``r99`` itself can be compared with the nominal gap, which holds only while
δ ≪ γ0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from rotorcm.bearings import BearingGeometry
from rotorcm.errors import ParameterError
from rotorcm.validation import check_range

__all__ = [
    "VcModulation",
    "bearing_load_n",
    "hertz_deflection_m",
    "journal_sinks_m",
    "nominal_vc_bound_m",
    "pitch_angles_rad",
    "sink_over_cage_angle_m",
    "vc_line_m",
    "vc_modulation_evidence",
]


def hertz_deflection_m(load_n: float, gap_m: float, bearing: BearingGeometry) -> float:
    """Deflection ``r − γ`` (m) of a journal under the radial load ``load_n`` (N) in a bearing
    of radial gap ``gap_m`` (m) with a ball in the load direction: the root of ``Σ_j Kb
    max(r cos θ_j − γ, 0)^{3/2} cos θ_j = W`` (docs/model.md §1.3, eq. 1), the cage angle
    φ = 0 of :func:`sink_over_cage_angle_m`.

    Raises
    ------
    ParameterError
        A negative load or gap.
    """
    check_range("load_n", load_n, 0.0, 1e9)
    check_range("gap_m", gap_m, 0.0, 1.0)
    return float(journal_sinks_m(load_n, np.array([gap_m]), bearing, np.zeros(1))[0, 0]) - gap_m


def bearing_load_n(*, disc_mass_kg: float, journal_mass_kg: float, gravity_m_per_s2: float,
                   eccentricity_m: float, shaft_hz: float) -> float:
    """Largest radial load of one of the two bearings (N): its share of the rotor weight,
    ``(m_d/2 + m_b) g``, plus half the disc's unbalance force ``m_d e ω²/2`` (below the
    first bending mode the shaft passes it on to the bearings)."""
    w = 2.0 * math.pi * shaft_hz
    return ((disc_mass_kg / 2.0 + journal_mass_kg) * gravity_m_per_s2
            + disc_mass_kg * eccentricity_m * w * w / 2.0)


# ---- h5 (issue 15): the VC modulation a nominal gap allows, without a reference ----------

#: cage angles per ball pitch of the quasi-static sink (one VC period; 64 resolve the cusps
#: of a ball entering or leaving the load zone to well below the 3 dB model tolerance)
_N_ANGLES = 64
#: gaps between 0 and the alarm gap searched for the largest nominal VC line
_N_GAPS = 24
#: bisection steps of the sink: the bracket shrinks by 2^-60, far below a nanometre
_BISECTION_STEPS = 60


def sink_over_cage_angle_m(load_n: float, gap_m: float, bearing: BearingGeometry, *,
                           n_angles: int = _N_ANGLES) -> np.ndarray:
    """Quasi-static sink ``r(φ)`` of a journal along the load over one ball pitch (m).

    Per cage angle ``φ`` (``n_angles`` over ``2π/Nb``, one VC period) the root ``r`` of
    ``Σ_j Kb max(r cos θ_j − γ, 0)^{3/2} cos θ_j = W``, ``θ_j = φ + 2πj/Nb`` (docs/model.md
    §1.3, eq. 1; the load direction only), by a vectorized bisection: the left side grows
    monotonically with ``r`` from −W where the nearest ball just touches to ≥ 0 where it
    alone carries W.

    Raises
    ------
    ParameterError
        A negative load or gap, or fewer than 8 angles.
    """
    check_range("load_n", load_n, 0.0, 1e9)
    check_range("gap_m", gap_m, 0.0, 1.0)
    check_range("n_angles", n_angles, 8, 1e5)
    phi = pitch_angles_rad(bearing, n_angles)
    return journal_sinks_m(load_n, np.array([gap_m]), bearing, phi)[0]


def pitch_angles_rad(bearing: BearingGeometry, n_angles: int) -> np.ndarray:
    """``n_angles`` cage angles evenly over one ball pitch ``2π/Nb``, from 0 (rad)."""
    return np.arange(int(n_angles)) / int(n_angles) * 2.0 * math.pi / bearing.n_balls


def journal_sinks_m(load_n: float, gaps_m: np.ndarray, bearing: BearingGeometry, phi: np.ndarray
           ) -> np.ndarray:
    """Sink ``r`` (m) along the load per gap and cage angle ``phi`` (rad), shape (gaps,
    angles): the one solve of the contact balance that :func:`sink_over_cage_angle_m`,
    :func:`hertz_deflection_m` and :func:`~fault_analyzer_node.position.static_sink_m`
    share."""
    g = np.asarray(gaps_m, dtype=np.float64)[:, None]
    if load_n == 0.0:
        return np.broadcast_to(g, (g.shape[0], phi.size)).copy()
    kb = bearing.hertz_constant_n_per_m1_5
    c = np.cos(phi[:, None] + 2.0 * math.pi * np.arange(bearing.n_balls)[None, :] /
               bearing.n_balls)
    cmax = np.maximum(c.max(axis=1), 1e-3)[None, :]
    lo = g / cmax
    hi = (g + (load_n / (kb * cmax)) ** (2.0 / 3.0)) / cmax
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        f = kb * np.sum(np.maximum(mid[..., None] * c - g[..., None], 0.0) ** 1.5 * c,
                        axis=-1) - load_n
        lo = np.where(f < 0.0, mid, lo)
        hi = np.where(f < 0.0, hi, mid)
    return 0.5 * (lo + hi)


def vc_line_m(load_n: float, gap_m: float, bearing: BearingGeometry, *,
              n_angles: int = _N_ANGLES) -> float:
    """Amplitude of the VC line (first harmonic of ``f_vc``) of the quasi-static sink (m):
    ``2|R_1|/n`` of the discrete Fourier series of :func:`sink_over_cage_angle_m`, the peak
    amplitude an amplitude spectrum shows at ``f_vc``.

    A larger gap against the Hertz deflection δ(W) leaves fewer balls in the load zone: the
    journal drops further as the loaded ball moves away from the load direction, so the
    modulation grows (JIS 6306 rotor, W = 197 N, δ ≈ 6 µm: 0.23 µm at γ = 10 µm, 0.87 µm at
    40 µm, 2.5 µm at 80 µm; not monotonic where one- and two-ball support alternate).
    """
    r = sink_over_cage_angle_m(load_n, gap_m, bearing, n_angles=n_angles)
    return float(2.0 * abs(np.fft.rfft(r)[1]) / r.size)


def nominal_vc_bound_m(bearing: BearingGeometry, *, loads_n: tuple[float, ...],
                       gap_limit_m: float, n_harmonics: int = 1,
                       n_gaps: int = _N_GAPS) -> np.ndarray:
    """Largest quasi-static VC harmonics (m) of any gap up to ``gap_limit_m`` (m) under any
    of ``loads_n`` (N): what a bearing that is not excessively loose can show at its journal,
    the amplitudes of ``q·f_vc``, q = 1…``n_harmonics`` (shape (n_harmonics,)).

    The gaps are ``k/n_gaps × gap_limit_m``, k = 1…``n_gaps``: the lines are not monotonic in
    the gap (one- and two-ball support alternate), so the bound is the maximum over the whole
    range below the alarm, not the value at the nominal gap.

    Raises
    ------
    ParameterError
        A gap limit ≤ 0, no load, a negative load, ``n_harmonics`` outside 1…8.
    """
    check_range("gap_limit_m", gap_limit_m, 0.0, 1.0, lo_open=True)
    check_range("n_harmonics", n_harmonics, 1, 8)
    if not loads_n:
        raise ParameterError("loads_n", loads_n, "at least one load (N)")
    gaps = gap_limit_m * np.arange(1, int(n_gaps) + 1) / int(n_gaps)
    out = np.zeros(int(n_harmonics))
    for w in loads_n:
        check_range("load_n", w, 0.0, 1e9)
        r = journal_sinks_m(w, gaps, bearing, pitch_angles_rad(bearing, _N_ANGLES))
        amp = 2.0 * np.abs(np.fft.rfft(r, axis=1)[:, 1:int(n_harmonics) + 1]) / _N_ANGLES
        out = np.maximum(out, amp.max(axis=0))
    return out


@dataclass(frozen=True, slots=True)
class VcModulation:
    """The measured VC harmonics of the journals against the largest ones a gap below the
    alarm makes (the evidence of :func:`~fault_analyzer_node.rules.rule_excessive_clearance`
    without journal position or baseline).

    Attributes
    ----------
    measured_m : tuple of float
        Largest ``q·f_vc`` line (amplitude, m; 0 = none above the floor), q = 1, 2, …, on the
        journals' load-axis displacement channels.
    bound_m : tuple of float
        :func:`nominal_vc_bound_m` under the static load and the unbalance force, times the
        disc mode's amplification ``1/(1 − (q f_vc/f_n)²)`` (m).
    channel : str
        Channel of the largest VC line.
    vc_hz : float
        The VC frequency (Hz).
    natural_hz : float
        Natural frequency of the disc on its shaft (Hz), the quasi-static limit's scale.
    gap_limit_m : float
        The alarm gap the bound is taken up to (m).
    """

    measured_m: tuple[float, ...]
    bound_m: tuple[float, ...]
    channel: str
    vc_hz: float
    natural_hz: float
    gap_limit_m: float

    @property
    def ratios_db(self) -> tuple[float, ...]:
        """``20 log10(measured / bound)`` per harmonic (dB; −inf without a measured line)."""
        return tuple(20.0 * math.log10(m / b) if m > 0.0 and b > 0.0 else -math.inf
                     for m, b in zip(self.measured_m, self.bound_m, strict=True))

    @property
    def ratio_db(self) -> float:
        """The largest of :attr:`ratios_db` (dB)."""
        return max(self.ratios_db, default=-math.inf)

    def text(self) -> str:
        """Evidence text."""
        q = int(np.argmax(self.ratios_db)) + 1
        name = "VC" if q == 1 else f"{q}VC"
        return (f"{name} line {self.measured_m[q - 1] * 1e9:.0f} nm on the journals "
                f"({self.channel}), {self.ratio_db:+.1f} dB over the "
                f"{self.bound_m[q - 1] * 1e9:.0f} nm the quasi-static contact law allows any gap "
                f"up to {self.gap_limit_m * 1e6:.1f} µm under the static load (f_vc "
                f"{self.vc_hz:.1f} Hz = {self.vc_hz / self.natural_hz:.2f} × the disc's natural "
                f"frequency {self.natural_hz:.0f} Hz)")


def vc_modulation_evidence(vc_levels: Mapping[str, Mapping[int, float]],
                           channels: Sequence[str], *, bearing: BearingGeometry,
                           disc_mass_kg: float, journal_mass_kg: float,
                           shaft_stiffness_n_per_m: float, gravity_m_per_s2: float,
                           eccentricity_m: float, shaft_hz: float, vc_hz: float,
                           gap_ratio: float, quasi_static_ratio: float,
                           n_harmonics: int) -> VcModulation | None:
    """The journals' measured VC harmonics against :func:`nominal_vc_bound_m` (None when it
    does not apply).

    ``vc_levels`` are the displacement VC harmonics ``{channel: {q: amplitude (m)}}``; per
    q = 1…``n_harmonics`` the largest line of ``channels`` (the journals' load axis) is
    compared. The bound is taken up to the alarm gap ``gap_ratio × bearing.radial_gap_m``
    under the static weight share ``W = (m_d/2 + m_b) g`` and ``W ± F_u``, ``F_u = m_d e
    ω²/2`` the rotating unbalance force (the load it sweeps), and amplified by the disc mode
    ``1/(1 − (q f_vc/f_n)²)``, ``f_n = √(2 k1/m_d)/2π`` the disc's natural frequency on its
    two shaft halves (Hz). None when no channel shows a VC line (an absence: the modulation
    is small), or ``f_vc`` exceeds ``quasi_static_ratio × f_n``, where the rotor's dynamics,
    not the contact law, set the lines.
    """
    if not any(c in vc_levels and 1 in vc_levels[c] for c in channels):
        return None
    if bearing.radial_gap_m <= 0.0 or disc_mass_kg <= 0.0:
        return None
    natural_hz = math.sqrt(2.0 * shaft_stiffness_n_per_m / disc_mass_kg) / (2.0 * math.pi)
    if vc_hz > quasi_static_ratio * natural_hz:
        return None
    w = (disc_mass_kg / 2.0 + journal_mass_kg) * gravity_m_per_s2
    f_u = disc_mass_kg * eccentricity_m * (2.0 * math.pi * shaft_hz) ** 2 / 2.0
    if w <= 0.0:
        return None
    loads = (w,) if f_u <= 0.0 else (max(0.0, w - f_u), w, w + f_u)
    limit = gap_ratio * bearing.radial_gap_m
    qs = np.arange(1, int(n_harmonics) + 1)
    amp = 1.0 / np.clip(1.0 - (qs * vc_hz / natural_hz) ** 2, 0.05, None)
    bound = nominal_vc_bound_m(bearing, loads_n=loads, gap_limit_m=limit,
                               n_harmonics=int(n_harmonics)) * amp
    measured = tuple(max((float(vc_levels[c].get(int(q), 0.0)) for c in channels
                          if c in vc_levels), default=0.0) for q in qs)
    channel = max((c for c in channels if c in vc_levels and 1 in vc_levels[c]),
                  key=lambda c: vc_levels[c][1])
    return VcModulation(measured, tuple(float(b) for b in bound), channel, vc_hz, natural_hz,
                        limit)
