"""Parameters of the gas journal bearing rotor on an elastomer suspension (docs/model.md §6, seed
000).

All values are SI. Values the seed does not give are tagged [A] in docs/model.md §6.7 and are
plain defaults here (R = 12.5 mm, C_r = 10 µm, m_b = 0.2 kg, axial wavelength L/2,
air at 20 °C, ambient 1.013e5 Pa). The shaft speed default (``speed_rad_s``) is
also [A]; ``docs/gas_bearing.md`` explains how it was chosen.

Conventions (docs/model.md §6.2, §6.6, §9 item 8):

- Frame fixed to the bearing sleeve; θ measured from +x towards +y, the journal surface
  moves in +θ. Film ``h = C_r − x_j cos θ − y_j sin θ − Δ(θ, η)`` with
  ``(x_j, y_j) = (x_s − x_b, y_s − y_b)``.
- Static load (gravity ``m_s g``) acts along ``load_angle_rad`` (angle from +x towards +y);
  the default π/2 means "+y points down, along the load", as in the seed's plots.
- Unbalance force ``m_s e ω²`` rotates with the shaft (:class:`UnbalanceConvention`).

References
----------
.. [1] Li, Yang, Li, Li, "Effects of surface waviness on the nonlinear vibration of gas
   lubricated bearing-rotor system", Shock and Vibration 2018, art. 8269384.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields, replace
from enum import Enum
from typing import Any

from rotorcm.errors import ParameterError
from rotorcm.paramspec import ParamSpec, Range
from rotorcm.validation import check_choice, check_range

__all__ = [
    "RANGES",
    "STANDARD_GRAVITY_M_S2",
    "GasJournalParams",
    "TimeScheme",
    "UnbalanceConvention",
    "bearing_number",
    "param_specs",
]

#: Standard gravity (m/s²).
STANDARD_GRAVITY_M_S2 = 9.80665


class TimeScheme(Enum):
    """Time integration of the equations of motion (docs/model.md §6.6).

    SEED_TAYLOR
        The seed's explicit Taylor step per Δτ (``X ← X₀ + V₀Δτ + ½AΔτ²``,
        ``V ← V₀ + AΔτ``), film solved implicitly at the new position: one film solve
        per step.
    VERLET
        Same position update and one film solve per step, but the velocity takes the mean
        of the accelerations at both ends of the step (velocity Verlet). The squeeze-film
        force, which the film computes from the position change over the step, is then
        centred in time; the literal seed step lags it by half a step and goes numerically
        unstable at Δτ = 2π/200 for light rotors (see ``docs/gas_bearing.md``). Default.
    RK4
        Classical Runge–Kutta on (11); at each stage the film is advanced by backward
        Euler from the start-of-step pressure to the stage time: four film solves per
        step. For accuracy checks.
    """

    SEED_TAYLOR = "seed_taylor"
    VERLET = "verlet"
    RK4 = "rk4"


class UnbalanceConvention(Enum):
    """Direction of the unbalance force ``m_s e ω² u(τ)`` (docs/model.md §6.6, §9 item 7).

    CO_ROTATING
        ``u = (−sin τ, cos τ)``: rotates with the shaft (+θ), along +y at τ = 0.
        Physically consistent with the film's surface velocity (default).
    SEED_LITERAL
        ``u = (sin τ, cos τ)`` as printed in the seed's equation (10); in this frame
        it rotates against the shaft (mirror image of CO_ROTATING).
    """

    CO_ROTATING = "co_rotating"
    SEED_LITERAL = "seed_literal"


#: ranges of the numeric fields, checked in ``GasJournalParams.__post_init__`` and exposed as
#: parameter descriptor ranges (one source). The clearance, unbalance and waviness bounds
#: given here are the outer envelope; ``__post_init__`` narrows them to the other values
#: (C_r < 0.01 R, e_ub, A < C_r).
RANGES: dict[str, Range] = {
    "radius_m": Range(0.0, 1.0, lo_open=True),
    "clearance_m": Range(0.0, 0.01, lo_open=True, hi_open=True),
    "length_to_diameter": Range(0.05, 10.0),
    "viscosity_pa_s": Range(0.0, 1.0, lo_open=True),
    "ambient_pressure_pa": Range(0.0, 1e8, lo_open=True),
    "speed_rad_s": Range(0.0, 1e5, lo_open=True),
    "half_rotor_mass_kg": Range(0.0, 1e4, lo_open=True),
    "sleeve_mass_kg": Range(0.0, 1e4, lo_open=True),
    "elastomer_stiffness_n_per_m": Range(0.0, 1e12, lo_open=True),
    "elastomer_damping_ratio": Range(0.0, 10.0),
    "damping_exponent": Range(0.1, 3.0),
    "unbalance_m": Range(0.0, 0.01, hi_open=True),
    "load_angle_rad": Range(-2 * math.pi, 2 * math.pi),
    "gravity_m_s2": Range(0.0, 1e3),
    "circ_wave_number": Range(0, 64, integer=True),
    "circ_wave_amplitude_m": Range(0.0, 0.01, hi_open=True),
    "axial_wavelength_m": Range(0.0, 10.0),
    "axial_wave_amplitude_m": Range(0.0, 0.01, hi_open=True),
    "n_theta": Range(8, 4096, integer=True),
    "n_eta": Range(2, 4096, integer=True),
    "steps_per_revolution": Range(8, 100000, integer=True),
    "sor_factor": Range(0.0, 2.0, lo_open=True, hi_open=True),
    "sor_tolerance": Range(0.0, 1e-2, lo_open=True),
    "max_sweeps": Range(1, 10**7, integer=True),
    "rub_film_ratio": Range(0.0, 0.5),
}


@dataclass(frozen=True, slots=True)
class GasJournalParams:
    """Gas journal bearing–rotor–elastomer model, one bearing with half the rotor mass.

    Parameters
    ----------
    radius_m : float
        Journal radius R (m). [A] 12.5e-3.
    clearance_m : float
        Radial clearance C_r (m). [A] 10e-6.
    length_to_diameter : float
        L/D (-). [S000] 1.44.
    viscosity_pa_s : float
        Dynamic viscosity μ of the gas (Pa s). [A] air at 20 °C, 1.8e-5.
    ambient_pressure_pa : float
        Ambient pressure P_a at the bearing ends (Pa). [A] 1.013e5.
    speed_rad_s : float
        Shaft speed ω (rad/s). [A] see ``docs/gas_bearing.md``.
    half_rotor_mass_kg : float
        Half rotor mass m_s carried by this bearing (kg); the bifurcation parameter.
    sleeve_mass_kg : float
        Bearing sleeve mass m_b (kg). [A] 0.2.
    elastomer_stiffness_n_per_m : float
        Elastomer ring stiffness k (N/m). [S000] 4e6.
    elastomer_damping_ratio : float
        Suspension damping ratio ξ (-); ``c = 2ξ√(k m_b)``. [S000] 0.005.
    damping_exponent : float
        Exponent γ of the damper force ``sign(ẋ_b) c |ẋ_b|^γ`` (-). [S000] 1.
    unbalance_m : float
        Mass eccentricity e_ub of the rotor (m). [S000] 0.15e-6.
    unbalance_convention : UnbalanceConvention
        Rotation sense of the unbalance force.
    load_angle_rad : float
        Direction of the static load from +x towards +y (rad). Default π/2 (+y down).
    gravity_m_s2 : float
        Gravity magnitude (m/s²); 0 removes the static load.
    sleeve_gravity : bool
        Also load the sleeve with ``m_b g`` (the seed does not [S000]).
    circ_wave_number : int
        Number of circumferential waves N on the bore (-); 0 = none.
    circ_wave_amplitude_m : float
        Circumferential waviness amplitude A (m); ``Δ = A sin(Nθ)``.
    axial_wavelength_m : float
        Axial waviness wavelength λ_a (m); 0 selects the [A] default L/2.
    axial_wave_amplitude_m : float
        Axial waviness amplitude (m); ``Δ = A_a sin(2π y/λ_a)``.
    n_theta : int
        Circumferential grid points N_θ (periodic). [A] 72.
    n_eta : int
        Axial grid intervals N_η over the length (N_η + 1 nodes, ends at ambient). [A] 16.
    steps_per_revolution : int
        Time steps per revolution; Δτ = 2π/steps_per_revolution. [A] 200.
    sor_factor : float
        Over-relaxation factor ω_SOR of the transient Gauss–Seidel sweeps (-). [A] 1.3.
    sor_tolerance : float
        Convergence bound on max|ΔP| per sweep (-). Default 1e-8; the seed's 1e-6 [S000]
        is reached after a single sweep from the extrapolated warm start, and the inexact
        films then feed a spurious high-frequency (5–8X) growth at ω ≈ 1250 rad/s
        (``docs/gas_bearing.md``).
    max_sweeps : int
        Sweep limit per film solve.
    scheme : TimeScheme
        Integrator of the equations of motion.
    rub_film_ratio : float
        A state with ``min H ≤ rub_film_ratio`` is a rub (contact) and stops the run (-).
    """

    radius_m: float = 12.5e-3
    clearance_m: float = 10e-6
    length_to_diameter: float = 1.44
    viscosity_pa_s: float = 1.8e-5
    ambient_pressure_pa: float = 1.013e5
    speed_rad_s: float = 1500.0
    half_rotor_mass_kg: float = 0.18
    sleeve_mass_kg: float = 0.2
    elastomer_stiffness_n_per_m: float = 4e6
    elastomer_damping_ratio: float = 0.005
    damping_exponent: float = 1.0
    unbalance_m: float = 0.15e-6
    unbalance_convention: UnbalanceConvention = UnbalanceConvention.CO_ROTATING
    load_angle_rad: float = math.pi / 2
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    sleeve_gravity: bool = False
    circ_wave_number: int = 0
    circ_wave_amplitude_m: float = 0.0
    axial_wavelength_m: float = 0.0
    axial_wave_amplitude_m: float = 0.0
    n_theta: int = 72
    n_eta: int = 16
    steps_per_revolution: int = 200
    sor_factor: float = 1.3
    sor_tolerance: float = 1e-8
    max_sweeps: int = 2000
    scheme: TimeScheme = TimeScheme.VERLET
    rub_film_ratio: float = 0.01

    def __post_init__(self) -> None:
        for key, rng in RANGES.items():
            rng.check(key, getattr(self, key))
        # thin-film (Reynolds) assumption: C_r well below R
        check_range("clearance_m", self.clearance_m, 0.0, 0.01 * self.radius_m, lo_open=True,
                    hi_open=True)
        check_range("unbalance_m", self.unbalance_m, 0.0, self.clearance_m, hi_open=True)
        check_choice("unbalance_convention", self.unbalance_convention, list(UnbalanceConvention))
        if not isinstance(self.sleeve_gravity, bool):
            raise ParameterError("sleeve_gravity", self.sleeve_gravity, "True or False")
        nw = self.circ_wave_number
        check_range("circ_wave_amplitude_m", self.circ_wave_amplitude_m, 0.0, self.clearance_m,
                    hi_open=True)
        check_range("axial_wave_amplitude_m", self.axial_wave_amplitude_m, 0.0, self.clearance_m,
                    hi_open=True)
        total = self.circ_wave_amplitude_m + self.axial_wave_amplitude_m
        if total >= 0.9 * self.clearance_m:
            raise ParameterError(
                "circ_wave_amplitude_m + axial_wave_amplitude_m", total,
                f"< 0.9·clearance_m = {0.9 * self.clearance_m:g} (docs/model.md §6.2: H_min > 0)")
        if nw > 0 and self.n_theta < 8 * nw:
            raise ParameterError("n_theta", self.n_theta,
                                 f">= 8 points per wave = {8 * nw} for circ_wave_number={nw}")
        check_choice("scheme", self.scheme, list(TimeScheme))

    # ----------------------------------------------------------------- derived values
    def with_updates(self, **updates: object) -> GasJournalParams:
        """Validated copy with flat keys changed; values may be strings (``--set KEY=VALUE``).

        Raises
        ------
        ParameterError
            Unknown key (lists the valid keys) or invalid value.
        """
        by_name = {f.name: f for f in fields(self)}
        changed: dict[str, Any] = {}
        for key, value in updates.items():
            if key not in by_name:
                raise ParameterError(key, value, "one of " + ", ".join(sorted(by_name)))
            changed[key] = _coerce(key, getattr(self, key), value)
        return replace(self, **changed)

    def set_param(self, key: str, value: object) -> GasJournalParams:
        """Copy with one flat key changed (see :meth:`with_updates`)."""
        return self.with_updates(**{key: value})

    def as_flat_dict(self) -> dict[str, object]:
        """Flat key -> value (enums as their string value), plus ``model: gas_journal``."""
        out: dict[str, object] = {"model": "gas_journal"}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.value if isinstance(v, Enum) else v
        return out

    def to_json(self) -> str:
        """The full parameter set as JSON (for bag metadata)."""
        return json.dumps(self.as_flat_dict(), sort_keys=True)

    @classmethod
    def from_flat_dict(cls, data: dict[str, object]) -> GasJournalParams:
        """Inverse of :meth:`as_flat_dict` (round trip; ``model`` is ignored)."""
        data = {k: v for k, v in data.items() if k != "model"}
        return cls().with_updates(**data)

    @property
    def length_m(self) -> float:
        """Bearing length L = 2R·(L/D) (m)."""
        return 2.0 * self.radius_m * self.length_to_diameter

    @property
    def bearing_number(self) -> float:
        """Λ = (6μω/P_a)(R/C_r)² (-), docs/model.md §6.3 / §8 check 23."""
        return bearing_number(self.viscosity_pa_s, self.speed_rad_s, self.ambient_pressure_pa,
                              self.radius_m, self.clearance_m)

    @property
    def force_scale_n(self) -> float:
        """Force scale P_a R L (N); ``F = f/(P_a R L)``."""
        return self.ambient_pressure_pa * self.radius_m * self.length_m

    @property
    def damping_n_s_per_m(self) -> float:
        """Elastomer damping coefficient c = 2ξ√(k m_b) (N s/m when γ = 1), §8 check 25."""
        return 2.0 * self.elastomer_damping_ratio * math.sqrt(
            self.elastomer_stiffness_n_per_m * self.sleeve_mass_kg)

    @property
    def axial_wavelength_effective_m(self) -> float:
        """Axial wavelength used (m): ``axial_wavelength_m`` or the [A] default L/2."""
        return self.axial_wavelength_m if self.axial_wavelength_m > 0 else 0.5 * self.length_m

    @property
    def shaft_hz(self) -> float:
        """Shaft rotation frequency ω/2π (Hz)."""
        return self.speed_rad_s / (2.0 * math.pi)

    @property
    def sample_rate_hz(self) -> float:
        """Output sample rate = steps_per_revolution · ω/2π (Hz): one sample per step."""
        return self.steps_per_revolution * self.shaft_hz

    @property
    def dtau(self) -> float:
        """Nondimensional time step Δτ = 2π/steps_per_revolution (-)."""
        return 2.0 * math.pi / self.steps_per_revolution

    def nondimensional(self) -> dict[str, float]:
        """Groups of docs/model.md §6.6 (11): M_s, M_b, K, C, ρ, F_ex, F_ey, F_bx, F_by, Λ, γ."""
        scale = self.force_scale_n
        cw2 = self.clearance_m * self.speed_rad_s**2
        gam = self.damping_exponent
        load_s = self.half_rotor_mass_kg * self.gravity_m_s2 / scale
        load_b = (self.sleeve_mass_kg * self.gravity_m_s2 / scale) if self.sleeve_gravity else 0.0
        ca, sa = math.cos(self.load_angle_rad), math.sin(self.load_angle_rad)
        return {
            "M_s": self.half_rotor_mass_kg * cw2 / scale,
            "M_b": self.sleeve_mass_kg * cw2 / scale,
            "K": self.elastomer_stiffness_n_per_m * self.clearance_m / scale,
            "C": self.damping_n_s_per_m * (self.clearance_m * self.speed_rad_s) ** gam / scale,
            "gamma": gam,
            "rho": self.unbalance_m / self.clearance_m,
            "F_ex": load_s * ca,
            "F_ey": load_s * sa,
            "F_bx": load_b * ca,
            "F_by": load_b * sa,
            "Lambda": self.bearing_number,
        }


def bearing_number(viscosity_pa_s: float, speed_rad_s: float, ambient_pressure_pa: float,
                   radius_m: float, clearance_m: float) -> float:
    """Bearing number Λ = (6 μ ω / P_a)(R/C_r)² (-).

    Parameters
    ----------
    viscosity_pa_s : float
        Dynamic viscosity μ (Pa s).
    speed_rad_s : float
        Shaft speed ω (rad/s).
    ambient_pressure_pa : float
        Ambient pressure P_a (Pa).
    radius_m, clearance_m : float
        Journal radius R and radial clearance C_r (m).

    Returns
    -------
    float
        Λ (-). docs/model.md §6.3 [S000]; e.g. μ = 1.8e-5, ω = 6283, P_a = 1.013e5, R/C_r = 1250
        gives 10.5 (docs/model.md §8 check 23).
    """
    return 6.0 * viscosity_pa_s * speed_rad_s / ambient_pressure_pa * (radius_m / clearance_m) ** 2


def _coerce(key: str, current: object, value: object) -> object:
    """Convert ``value`` (possibly a string) to the type of the field's current value."""
    if isinstance(current, Enum):
        enum_type = type(current)
        if isinstance(value, enum_type):
            return value
        try:
            return enum_type(str(value).lower())
        except ValueError:
            raise ParameterError(key, value, "one of " + ", ".join(m.value for m in enum_type)) \
                from None
    if isinstance(current, bool):
        if isinstance(value, str):
            low = value.strip().lower()
            if low in ("true", "1", "yes", "on"):
                return True
            if low in ("false", "0", "no", "off"):
                return False
            raise ParameterError(key, value, "true or false")
        return value
    if isinstance(value, str):
        try:
            num = float(value)
        except ValueError:
            raise ParameterError(key, value, "a number") from None
        if isinstance(current, int):
            return int(num) if num.is_integer() else num  # check_int rejects non-integers
        return num
    return value


#: unit of each flat key (SI; "" for dimensionless, counts and choices)
_UNITS = {
    "radius_m": "m", "clearance_m": "m", "viscosity_pa_s": "Pa s", "ambient_pressure_pa": "Pa",
    "speed_rad_s": "rad/s", "half_rotor_mass_kg": "kg", "sleeve_mass_kg": "kg",
    "elastomer_stiffness_n_per_m": "N/m", "unbalance_m": "m", "load_angle_rad": "rad",
    "gravity_m_s2": "m/s^2", "circ_wave_amplitude_m": "m", "axial_wavelength_m": "m",
    "axial_wave_amplitude_m": "m",
}


def param_specs(params: GasJournalParams | None = None) -> list[ParamSpec]:
    """Flat parameters (name, default, unit, description, range) for node declarations and
    CLI help.

    The ranges are :data:`RANGES`, the ones :class:`GasJournalParams` checks; the
    cross-parameter limits (e.g. ``clearance_m`` < 0.01 ``radius_m``) are checked by it on
    every set.
    """
    params = GasJournalParams() if params is None else params
    doc = GasJournalParams.__doc__ or ""
    specs = []
    for f in fields(params):
        value = getattr(params, f.name)
        choices: tuple[str, ...] = ()
        if isinstance(value, Enum):
            choices = tuple(m.value for m in type(value))
            value = value.value
        head = doc.split(f"    {f.name} :", 1)
        text = head[1].split("\n", 2)[1].strip() if len(head) == 2 else f.name
        rng = RANGES.get(f.name)
        bounds: dict[str, Any] = ({"lo": rng.lo, "hi": rng.hi, "lo_open": rng.lo_open,
                                   "hi_open": rng.hi_open} if rng else {})
        specs.append(ParamSpec(name=f.name, default=value, description=text,
                               unit=_UNITS.get(f.name, ""), choices=choices, **bounds))
    return specs
