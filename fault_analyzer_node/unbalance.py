"""Mass eccentricity of the disc from the force balance of its equation of motion (no rclpy).

The disc of the three-mass rotor obeys (docs/model.md §2.2, eq. 6)

    m_d ẍ_d + c_d ẋ_d + f(Δ_L) + f(Δ_R) = m_d e ω² (cos(ωt + φ_u), sin(ωt + φ_u)) (− m_d g ŷ)

with ``Δ_k`` the deflection of shaft half ``k`` (disc minus journal) and ``f`` its restoring
law (5a/5b, linear plus cubic). The unbalance is the only forcing at the shaft frequency
that turns forward with the shaft, so the forward 1X component of the left-hand side,
computed from the measured disc and journal displacements, is ``m_d e ω² e^{iφ_u}``:

    e = |⟨(F_x + i F_y) e^{−iωt}⟩| / (m_d ω²)

``ẍ`` and ``ẋ`` enter through the 1X phasor of ``x_d`` (``−ω²`` and ``iω``), so the samples
are never differentiated; the shaft law is evaluated on the samples (the cubic term and the
static sag included). Any other fault (clearance, waviness, spalls) adds forces on the
journals and lines at other frequencies, not a forward 1X force on the disc, so the estimate
tells an unbalance from a loose bearing that merely amplifies a small residual 1X.

The estimate needs the rotor's masses, stiffnesses and damping (:class:`RotorModel`; a
simulated bag carries them, a measured machine needs them from its design data) and
DC-coupled displacement probes at the disc and at both journals, measured from a fixed
frame. Without them there is no estimate and the unbalance is judged from its lines only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from rotorcm.errors import ParameterError
from rotorcm.validation import check_range

__all__ = ["ROTOR_CHANNELS", "RotorModel", "UnbalanceEstimate", "estimate_eccentricity"]

#: displacement channels of the disc and of the left and right journals (x, y each), as the
#: simulator names them
ROTOR_CHANNELS = ("disc_x", "disc_y", "journal_l_x", "journal_l_y", "journal_r_x",
                  "journal_r_y")


@dataclass(frozen=True, slots=True)
class RotorModel:
    """What the force balance of the disc needs (SI units; docs/model.md §2, §3.2).

    Attributes
    ----------
    disc_mass_kg : float
        Disc mass ``m_d`` (kg).
    shaft_stiffness_n_per_m : float
        Linear stiffness ``k1`` of one shaft half (N/m).
    cubic_stiffness_n_per_m3 : float
        Cubic coefficient ``k3`` of one shaft half (N/m³).
    disc_damping_n_s_per_m : float
        Viscous damping ``c_d`` of the disc (N s/m).
    shaft_law : str
        ``isotropic`` (5a) or ``component_wise`` (5b).
    journal_mass_kg : float
        Mass of each journal ``m_b`` (kg); with gravity, the bearings' static load.
    gravity_m_per_s2 : float
        Gravity along −y (m/s²).
    """

    disc_mass_kg: float
    shaft_stiffness_n_per_m: float
    cubic_stiffness_n_per_m3: float = 0.0
    disc_damping_n_s_per_m: float = 0.0
    shaft_law: str = "isotropic"
    journal_mass_kg: float = 0.0
    gravity_m_per_s2: float = 9.81

    def __post_init__(self) -> None:
        check_range("disc_mass_kg", self.disc_mass_kg, 0.0, 1e4, lo_open=True)
        check_range("shaft_stiffness_n_per_m", self.shaft_stiffness_n_per_m, 0.0, 1e12,
                    lo_open=True)
        check_range("cubic_stiffness_n_per_m3", self.cubic_stiffness_n_per_m3, 0.0, 1e22)
        check_range("disc_damping_n_s_per_m", self.disc_damping_n_s_per_m, 0.0, 1e7)
        check_range("journal_mass_kg", self.journal_mass_kg, 0.0, 1e4)
        check_range("gravity_m_per_s2", self.gravity_m_per_s2, 0.0, 100.0)
        if self.shaft_law not in ("isotropic", "component_wise"):
            raise ParameterError("shaft_law", self.shaft_law, "isotropic or component_wise")

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> RotorModel | None:
        """Model from a flat parameter mapping (a bag's ``rotorcm.sim_params``, a preset's
        ``[rotor]`` table); None when the mapping has no disc mass or shaft stiffness.

        Raises
        ------
        ParameterError
            A value out of range.
        """
        if "disc_mass_kg" not in values or "shaft_stiffness_n_per_m" not in values:
            return None
        law = values.get("shaft_law", "isotropic")
        return cls(disc_mass_kg=float(values["disc_mass_kg"]),  # type: ignore[arg-type]
                   shaft_stiffness_n_per_m=float(
                       values["shaft_stiffness_n_per_m"]),  # type: ignore[arg-type]
                   cubic_stiffness_n_per_m3=float(
                       values.get("cubic_stiffness_n_per_m3", 0.0)),  # type: ignore[arg-type]
                   disc_damping_n_s_per_m=float(
                       values.get("disc_damping_n_s_per_m", 0.0)),  # type: ignore[arg-type]
                   shaft_law=str(getattr(law, "value", law)),
                   journal_mass_kg=float(
                       values.get("journal_mass_kg", 0.0)),  # type: ignore[arg-type]
                   gravity_m_per_s2=float(
                       values.get("gravity_m_per_s2", 9.81)))  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True)
class UnbalanceEstimate:
    """Result of :func:`estimate_eccentricity`.

    Attributes
    ----------
    eccentricity_m : float
        Mass eccentricity ``e`` of the disc (m).
    phase_rad : float
        Unbalance phase ``φ_u`` from the record's first sample (rad).
    shaft_hz : float
        Shaft speed used (Hz).
    """

    eccentricity_m: float
    phase_rad: float
    shaft_hz: float

    @property
    def grade_mm_s(self) -> float:
        """Balance quality ``G = e·Ω`` (mm/s, ISO 21940-11), for comparison with the grades
        G 0.4 … G 40."""
        return self.eccentricity_m * 2.0 * math.pi * self.shaft_hz * 1e3


def _restoring(dx: np.ndarray, dy: np.ndarray, rotor: RotorModel
               ) -> tuple[np.ndarray, np.ndarray]:
    """Force of one shaft half on the disc's equation, ``f(Δ)`` of eq. (5a) or (5b) (N)."""
    k1, k3 = rotor.shaft_stiffness_n_per_m, rotor.cubic_stiffness_n_per_m3
    if rotor.shaft_law == "isotropic":
        g = k1 + k3 * (dx * dx + dy * dy)
        return g * dx, g * dy
    return k1 * dx + k3 * dx**3, k1 * dy + k3 * dy**3


def estimate_eccentricity(samples: np.ndarray, channel_names: Sequence[str],
                          sample_rate_hz: float, shaft_hz: float, rotor: RotorModel,
                          *, channels: Sequence[str] = ROTOR_CHANNELS
                          ) -> UnbalanceEstimate | None:
    """Disc mass eccentricity from the forward 1X force of the disc equation (module doc).

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        Displacement record (m), DC-coupled, from a fixed frame.
    channel_names : sequence of str
        Names of the rows of ``samples``.
    sample_rate_hz, shaft_hz : float
        Sample rate and shaft speed (Hz).
    rotor : RotorModel
        Disc mass, shaft law and damping.
    channels : sequence of str
        Disc x, y, left journal x, y, right journal x, y channel names.

    Returns
    -------
    UnbalanceEstimate or None
        None when a channel is missing or the record holds less than one shaft turn.

    Raises
    ------
    ParameterError
        ``channels`` not six names, or a non-positive rate or speed.
    """
    if len(channels) != 6:
        raise ParameterError("channels", tuple(channels), "six names: disc x, y, left and "
                             "right journal x, y")
    check_range("sample_rate_hz", sample_rate_hz, 0.0, 1e9, lo_open=True)
    check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)
    names = list(channel_names)
    if any(c not in names for c in channels):
        return None
    x = np.asarray(samples, dtype=np.float64)
    turns = int(x.shape[1] * shaft_hz / sample_rate_hz)
    if turns < 1:
        return None
    n = round(turns * sample_rate_hz / shaft_hz)  # whole turns: no 1X leakage of the mean
    xd, yd, xl, yl, xr, yr = (x[names.index(c), :n] for c in channels)
    fxl, fyl = _restoring(xd - xl, yd - yl, rotor)
    fxr, fyr = _restoring(xd - xr, yd - yr, rotor)
    w = 2.0 * math.pi * shaft_hz
    rot = np.exp(-1j * w * np.arange(n) / sample_rate_hz)
    z_d = np.mean((xd + 1j * yd) * rot)  # forward 1X phasor of the disc
    f_shaft = np.mean((fxl + fxr + 1j * (fyl + fyr)) * rot)
    force = (-rotor.disc_mass_kg * w * w + 1j * w * rotor.disc_damping_n_s_per_m) * z_d \
        + f_shaft
    e = abs(force) / (rotor.disc_mass_kg * w * w)
    return UnbalanceEstimate(eccentricity_m=float(e), phase_rad=float(np.angle(force)),
                             shaft_hz=float(shaft_hz))
