"""Validated, frozen parameter sets of the rolling-ball-bearing rotor simulator (SI units).

Every value tagged [A] in ``../shared/physics/SPEC.md`` is a field here with that default.
Each field carries metadata (unit, allowed range, description) from which validation,
``rotorcm simulate --help`` and the flat ``--set KEY=VALUE`` path are generated, so a range is
written once.

Groups (one dataclass each) and the flat keys they own:

- :class:`RotorParams` — three lumped masses, shaft law (SPEC §2, §3.2).
- :class:`UnbalanceParams` — disc mass unbalance (SPEC §2.1).
- :class:`SpeedParams` — shaft speed in Hz (rpm only at the CLI edge).
- :class:`rotorcm.bearings.BearingGeometry` — the bearing, incl. the radial gap γ0 (SPEC §3.1).
- :class:`FaultParams` — waviness of both races and the balls (SPEC §1.4) and localized spalls.
- :class:`SensorParams` — simulated measurement noise.
- :class:`IntegratorParams` — Dormand–Prince tolerances (SPEC §5).

:class:`SimParams` bundles them; ``SimParams.from_preset("jis6306", **flat)`` reads a preset file
and ``params.with_updates(**flat)`` / ``params.set_param(key, value)`` return changed copies.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
from dataclasses import dataclass, field, fields
from typing import Any, NamedTuple

from rotorcm.bearings import GEOMETRY_RANGES, BearingGeometry, load_preset_table
from rotorcm.errors import ParameterError, PresetError
from rotorcm.paramspec import ParamSpec
from rotorcm.validation import check_int, check_range

__all__ = [
    "BearingModel",
    "BearingSide",
    "FaultParams",
    "IntegratorParams",
    "ParamInfo",
    "RotorParams",
    "SensorParams",
    "ShaftLaw",
    "SimParams",
    "SpeedParams",
    "UnbalanceParams",
    "bearing_specs",
    "describe_params",
    "param_keys",
]


class ShaftLaw(enum.Enum):
    """Restoring-force law of one shaft half (SPEC eq. 5)."""

    #: ``f = (k1 + k3 ρ²) Δ`` — frame invariant (default, SPEC 5a) [A]
    ISOTROPIC = "isotropic"
    #: ``f_x = k1 Δx + k3 Δx³``, ``f_y = k1 Δy + k3 Δy³`` (SPEC 5b)
    COMPONENT_WISE = "component_wise"


class BearingModel(enum.Enum):
    """Bearing force model."""

    #: Hertz ball contacts with clearance, varying compliance and faults (SPEC §1.5)
    HERTZ = "hertz"
    #: linear isotropic spring ``F = −k_lin (x, y)``: the linear limit used for validation
    LINEAR = "linear"


class BearingSide(enum.Enum):
    """Which bearing(s) carry the configured faults."""

    BOTH = "both"
    LEFT = "left"
    RIGHT = "right"


def _p(default: Any, unit: str, doc: str, lo: float | None = None, hi: float | None = None,
       *, lo_open: bool = False, hi_open: bool = False) -> Any:
    """Dataclass field with validation/documentation metadata."""
    return field(default=default, metadata={
        "unit": unit, "doc": doc, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open})


def _allowed_text(f: dataclasses.Field[Any]) -> str:
    md = f.metadata
    if isinstance(f.default, bool):
        return "true | false"
    if isinstance(f.default, enum.Enum):
        return " | ".join(m.value for m in type(f.default))
    if isinstance(f.default, int):
        return f"integer in [{md['lo']}, {md['hi']}]"
    left = "(" if md["lo_open"] else "["
    right = ")" if md["hi_open"] else "]"
    return f"{left}{md['lo']:g}, {md['hi']:g}{right}"


class _Validated:
    """Mixin: validate every field from its metadata in ``__post_init__``."""

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            default = f.default
            md = f.metadata
            if isinstance(default, bool):
                if not isinstance(value, bool):
                    raise ParameterError(f.name, value, "true | false")
            elif isinstance(default, enum.Enum):
                enum_type = type(default)
                if not isinstance(value, enum_type):
                    try:
                        value = enum_type(value)
                    except ValueError:
                        raise ParameterError(f.name, value, _allowed_text(f)) from None
                    object.__setattr__(self, f.name, value)
            elif isinstance(default, int):
                object.__setattr__(self, f.name, check_int(f.name, value, md["lo"], md["hi"]))
            else:
                v = check_range(f.name, value, md["lo"], md["hi"], lo_open=md["lo_open"],
                                hi_open=md["hi_open"])
                object.__setattr__(self, f.name, v)


@dataclass(frozen=True)
class RotorParams(_Validated):
    """Three-lumped-mass rotor (SPEC §2, values SPEC §3.2).

    Parameters are documented in the field metadata (unit, range); see :func:`describe_params`.
    """

    disc_mass_kg: float = _p(32.1, "kg", "disc mass m_d [C]", 0.0, 1e4, lo_open=True)
    journal_mass_kg: float = _p(4.0, "kg", "mass of each journal m_b [C]", 0.0, 1e4,
                                lo_open=True)
    shaft_stiffness_n_per_m: float = _p(2.5e7, "N/m", "linear stiffness k1 of one shaft half [C]",
                                        0.0, 1e12, lo_open=True)
    cubic_stiffness_n_per_m3: float = _p(1e16, "N/m^3",
                                         "cubic coefficient k3 of one shaft half (0 = linear) [A]",
                                         0.0, 1e22)
    disc_damping_n_s_per_m: float = _p(2100.0, "N s/m", "disc damping c_d [C]", 0.0, 1e7)
    journal_damping_n_s_per_m: float = _p(1050.0, "N s/m", "damping of each journal c_b [C]",
                                          0.0, 1e7)
    gravity_m_per_s2: float = _p(9.81, "m/s^2", "gravity g along -y", 0.0, 100.0)
    shaft_law: ShaftLaw = _p(ShaftLaw.ISOTROPIC, "-",  # noqa: RUF009 (field factory)
                             "shaft restoring law (SPEC 5a/5b) [A]")
    symmetric: bool = _p(False, "-", "use the symmetric 4-DOF reduction (x_L = x_R) for speed")
    bearing_model: BearingModel = _p(BearingModel.HERTZ, "-",  # noqa: RUF009 (field factory)
                                     "bearing force model (linear = validation limit)")
    linear_bearing_stiffness_n_per_m: float = _p(1e8, "N/m",
                                                 "stiffness of the linear bearing model [A]",
                                                 0.0, 1e12, lo_open=True)
    cage_initial_angle_rad: float = _p(0.0, "rad", "cage angle θ_0 at t = 0 (SPEC §1.2)",
                                       -2 * math.pi, 2 * math.pi)


@dataclass(frozen=True)
class UnbalanceParams(_Validated):
    """Disc mass unbalance ``F_u = m_d e ω² (cos(ωt+φ_u), sin(ωt+φ_u))`` (SPEC §2.1)."""

    eccentricity_m: float = _p(5e-5, "m", "mass eccentricity e of the disc [C] 0.05 mm typical",
                               0.0, 1e-3)
    unbalance_phase_rad: float = _p(0.0, "rad", "unbalance phase φ_u from the keyphasor",
                                    -2 * math.pi, 2 * math.pi)


@dataclass(frozen=True)
class SpeedParams(_Validated):
    """Constant shaft speed between parameter changes."""

    shaft_speed_hz: float = _p(1000.0 / 60.0, "Hz",
                               "shaft speed f_s (rev/s); 0-2000 rad/s suggested [A]", 0.0, 500.0)


@dataclass(frozen=True)
class FaultParams(_Validated):
    """Bearing faults (SPEC §1.4 waviness, plus localized spalls). Zero means healthy.

    Waviness profile per race ``P(φ) = P0 + Pmax cos(N φ + φ0)`` (SPEC eq. 4), positive =
    material protruding into the ball track. A spall of angular width ``w`` and depth ``d`` is
    a deflection loss ``−d`` while the contact point lies within ``±w/2`` of the spall centre.
    The radial gap γ0 is ``radial_gap_m`` of the bearing geometry.
    """

    outer_waviness_p0_m: float = _p(0.0, "m", "outer race initial amplitude P0 [A]", -1e-4, 1e-4)
    outer_waviness_pmax_m: float = _p(0.0, "m", "outer race maximum amplitude Pmax [A] (1 μm "
                                      "typical)", 0.0, 1e-4)
    outer_waviness_order: int = _p(7, "-", "outer race wave number N", 1, 500)
    outer_waviness_phase_rad: float = _p(0.0, "rad", "outer race waviness phase",
                                         -2 * math.pi, 2 * math.pi)
    inner_waviness_p0_m: float = _p(0.0, "m", "inner race initial amplitude P0 [A]", -1e-4, 1e-4)
    inner_waviness_pmax_m: float = _p(0.0, "m", "inner race maximum amplitude Pmax [A]",
                                      0.0, 1e-4)
    inner_waviness_order: int = _p(9, "-", "inner race wave number N", 1, 500)
    inner_waviness_phase_rad: float = _p(0.0, "rad", "inner race waviness phase",
                                         -2 * math.pi, 2 * math.pi)
    inner_waviness_rotates: bool = _p(True, "-", "inner-race profile turns with the shaft "
                                      "(false reproduces seed 002, SPEC §3.1)")
    ball_waviness_p0_m: float = _p(0.0, "m", "ball initial amplitude P0 [A]", -1e-4, 1e-4)
    ball_waviness_pmax_m: float = _p(0.0, "m", "ball maximum amplitude Pmax [A]", 0.0, 1e-4)
    ball_waviness_order: int = _p(2, "-", "ball wave number N (even orders act radially)", 1, 500)
    ball_waviness_phase_rad: float = _p(0.0, "rad", "ball waviness phase",
                                        -2 * math.pi, 2 * math.pi)
    ball_waviness_two_point: bool = _p(True, "-", "ball touches both races (2 cos terms, "
                                       "SPEC §1.4); false = single-term variant")
    ball_waviness_all_balls: bool = _p(False, "-", "all balls wavy with random phases "
                                       "(default: ball 1 only)")
    ball_waviness_seed: int = _p(0, "-", "seed of the random ball phases", 0, 2**31 - 1)
    outer_spall_depth_m: float = _p(0.0, "m", "outer-race spall depth (deflection loss) [A]",
                                    0.0, 1e-3)
    outer_spall_width_rad: float = _p(0.03, "rad", "outer-race spall angular width [A]",
                                      0.0, math.pi / 2, lo_open=True)
    outer_spall_angle_rad: float = _p(-math.pi / 2, "rad", "outer-race spall centre "
                                      "(-π/2 = bottom, load zone)", -2 * math.pi, 2 * math.pi)
    inner_spall_depth_m: float = _p(0.0, "m", "inner-race spall depth [A]", 0.0, 1e-3)
    inner_spall_width_rad: float = _p(0.03, "rad", "inner-race spall angular width [A]",
                                      0.0, math.pi / 2, lo_open=True)
    inner_spall_angle_rad: float = _p(0.0, "rad", "inner-race spall centre in the shaft frame",
                                      -2 * math.pi, 2 * math.pi)
    ball_spall_depth_m: float = _p(0.0, "m", "spall depth on ball 1 [A]", 0.0, 1e-3)
    ball_spall_width_rad: float = _p(0.2, "rad", "ball spall angular width on the ball [A]",
                                     0.0, math.pi / 2, lo_open=True)
    ball_spall_angle_rad: float = _p(0.0, "rad", "ball spall position on the ball surface",
                                     -2 * math.pi, 2 * math.pi)
    faulty_bearing: BearingSide = _p(BearingSide.BOTH, "-",  # noqa: RUF009 (field factory)
                                     "bearing(s) carrying the faults")


@dataclass(frozen=True)
class SensorParams(_Validated):
    """White Gaussian noise added to the simulated sensor outputs (not to the dynamics)."""

    noise_displacement_m: float = _p(0.0, "m", "displacement noise standard deviation", 0.0, 1e-3)
    noise_velocity_m_per_s: float = _p(0.0, "m/s", "velocity noise standard deviation", 0.0, 10.0)
    noise_acceleration_m_per_s2: float = _p(0.0, "m/s^2", "acceleration noise standard deviation "
                                            "(acceleration is published only when the sensor "
                                            "set holds it)", 0.0, 1e4)
    noise_seed: int = _p(0, "-", "seed of the noise generator", 0, 2**31 - 1)


@dataclass(frozen=True)
class IntegratorParams(_Validated):
    """Adaptive Dormand–Prince 5(4) settings (SPEC §5)."""

    rtol: float = _p(1e-8, "-", "relative tolerance (SPEC §5)", 1e-13, 1e-2)
    atol_m: float = _p(1e-12, "m", "absolute tolerance of displacements (SPEC §5)", 0.0, 1e-3,
                       lo_open=True)
    atol_m_per_s: float = _p(1e-9, "m/s", "absolute tolerance of velocities [A]", 0.0, 1.0,
                             lo_open=True)
    max_step_s: float = _p(0.0, "s", "step limit; 0 = min(T_s/128, T_vc/40) (SPEC §5)", 0.0, 1.0)


#: keys of BearingGeometry settable through the flat path (unit, description); the ranges are
#: BearingGeometry's own (:data:`rotorcm.bearings.GEOMETRY_RANGES`)
_BEARING_KEYS: dict[str, tuple[str, str]] = {
    "n_balls": ("-", "number of balls Nb"),
    "inner_race_contact_diameter_m": ("m", "inner race contact diameter r"),
    "outer_race_contact_diameter_m": ("m", "outer race contact diameter R (> r)"),
    "contact_angle_rad": ("rad", "contact angle α"),
    "hertz_constant_n_per_m1_5": ("N/m^1.5", "Hertz constant Kb of one ball"),
    "radial_gap_m": ("m", "radial gap γ0 per ball (catalogue Cr = 2 γ0) [A]"),
}


def _bearing_allowed(key: str) -> str:
    text = GEOMETRY_RANGES[key].text
    return text.replace("(0,", "(inner,") if key == "outer_race_contact_diameter_m" else text


_GROUPS: dict[str, type] = {
    "rotor": RotorParams,
    "unbalance": UnbalanceParams,
    "speed": SpeedParams,
    "faults": FaultParams,
    "sensor": SensorParams,
    "integrator": IntegratorParams,
}


def _key_owner() -> dict[str, str]:
    owner: dict[str, str] = {}
    for group, cls in _GROUPS.items():
        for f in fields(cls):
            if f.name in owner:  # pragma: no cover - guards the design
                raise RuntimeError(f"duplicate parameter key {f.name}")
            owner[f.name] = group
    for key in _BEARING_KEYS:
        owner[key] = "bearing"
    return owner


_OWNER = _key_owner()


class ParamInfo(NamedTuple):
    """Documentation of one flat parameter key."""

    key: str
    group: str
    unit: str
    allowed: str
    default: object
    doc: str


def param_keys() -> list[str]:
    """All flat parameter keys (sorted)."""
    return sorted(_OWNER)


def describe_params(bearing: BearingGeometry | None = None) -> list[ParamInfo]:
    """Unit, allowed range, default and description of every flat key, in group order."""
    out: list[ParamInfo] = []
    bearing = bearing or _default_bearing()
    for group, cls in _GROUPS.items():
        for f in fields(cls):
            default = f.default.value if isinstance(f.default, enum.Enum) else f.default
            out.append(ParamInfo(f.name, group, f.metadata["unit"], _allowed_text(f), default,
                                 f.metadata["doc"]))
    for key, (unit, doc) in _BEARING_KEYS.items():
        out.append(ParamInfo(key, "bearing", unit, _bearing_allowed(key), getattr(bearing, key),
                             doc))
    return out


def bearing_specs(bearing: BearingGeometry | None = None) -> list[ParamSpec]:
    """Parameter specs of the flat bearing keys, defaults from ``bearing`` (default the
    jis6306 preset), ranges from :data:`rotorcm.bearings.GEOMETRY_RANGES`."""
    bearing = bearing or _default_bearing()
    return [ParamSpec.ranged(key, getattr(bearing, key), doc, unit, GEOMETRY_RANGES[key])
            for key, (unit, doc) in _BEARING_KEYS.items()]


def _default_bearing() -> BearingGeometry:
    return BearingGeometry(**_preset_bearing("jis6306"))  # type: ignore[arg-type]


def _preset_bearing(name: str) -> dict[str, object]:
    table = dict(load_preset_table(name).get("bearing", {}))
    table["name"] = name
    return table


def _field_type(key: str) -> object:
    group = _OWNER[key]
    if group == "bearing":
        return 0 if key == "n_balls" else 0.0
    return next(f.default for f in fields(_GROUPS[group]) if f.name == key)


def _coerce(key: str, value: object) -> object:
    """Convert a string (CLI / ROS) to the field's type; other values pass through."""
    if not isinstance(value, str):
        return value
    proto = _field_type(key)
    text = value.strip()
    if isinstance(proto, bool):
        low = text.lower()
        if low in ("true", "1", "yes", "on"):
            return True
        if low in ("false", "0", "no", "off"):
            return False
        raise ParameterError(key, value, "true | false")
    if isinstance(proto, enum.Enum):
        return text
    try:
        num = float(text)
    except ValueError:
        raise ParameterError(key, value, "a number") from None
    if isinstance(proto, int):
        return int(num) if num.is_integer() else num
    return num


def _unknown_key(key: str) -> ParameterError:
    return ParameterError(key, "<unknown key>", "one of the keys " + ", ".join(param_keys()))


@dataclass(frozen=True)
class SimParams:
    """Complete parameter set of the ball-bearing rotor simulator.

    Build with :meth:`from_preset`; change with :meth:`with_updates` / :meth:`set_param`
    (flat keys = field names, see :func:`describe_params`).

    Raises
    ------
    ParameterError
        Inconsistent combination (e.g. a one-sided fault with the symmetric 4-DOF model).
    """

    bearing: BearingGeometry = field(default_factory=_default_bearing)
    rotor: RotorParams = field(default_factory=RotorParams)
    unbalance: UnbalanceParams = field(default_factory=UnbalanceParams)
    speed: SpeedParams = field(default_factory=SpeedParams)
    faults: FaultParams = field(default_factory=FaultParams)
    sensor: SensorParams = field(default_factory=SensorParams)
    integrator: IntegratorParams = field(default_factory=IntegratorParams)
    preset: str = "jis6306"

    def __post_init__(self) -> None:
        for group, cls in (("bearing", BearingGeometry), *_GROUPS.items()):
            if not isinstance(getattr(self, group), cls):
                raise ParameterError(group, getattr(self, group), f"a {cls.__name__}")
        if self.rotor.symmetric and self.faults.faulty_bearing is not BearingSide.BOTH:
            raise ParameterError("faulty_bearing", self.faults.faulty_bearing.value,
                                 "both (the symmetric 4-DOF model has identical bearings)")

    @classmethod
    def from_preset(cls, name: str = "jis6306", **updates: object) -> SimParams:
        """Parameters of preset ``name`` (``rotorcm/presets/<name>.toml``) with flat updates.

        Raises
        ------
        PresetError
            Unknown preset, section or key (lists the valid ones).
        ParameterError
            Invalid value or unknown update key.
        """
        table = load_preset_table(name)
        groups: dict[str, object] = {"bearing": BearingGeometry(**_preset_bearing(name))}
        for section, values in table.items():
            if section == "bearing":
                continue
            if section not in _GROUPS:
                msg = (f"preset {name!r}: unknown section [{section}]; valid sections are "
                       f"bearing, {', '.join(_GROUPS)}")
                raise PresetError(msg)
            valid = [f.name for f in fields(_GROUPS[section])]
            for key in values:
                if key not in valid:
                    msg = (f"preset {name!r}: unknown key {key!r} in [{section}]; valid keys "
                           f"are {', '.join(valid)}")
                    raise PresetError(msg)
            groups[section] = _GROUPS[section](**values)
        base = cls(preset=name, **groups)  # type: ignore[arg-type]
        return base.with_updates(**updates) if updates else base

    def with_updates(self, **updates: object) -> SimParams:
        """Copy with flat keys changed (values may be strings, as from ``--set``).

        Raises
        ------
        ParameterError
            Unknown key (lists the valid keys) or invalid value (names value and range).
        """
        per_group: dict[str, dict[str, object]] = {}
        for key, value in updates.items():
            if key not in _OWNER:
                raise _unknown_key(key)
            per_group.setdefault(_OWNER[key], {})[key] = _coerce(key, value)
        changed = {g: dataclasses.replace(getattr(self, g), **kv) for g, kv in per_group.items()}
        return dataclasses.replace(self, **changed)

    def set_param(self, key: str, value: object) -> SimParams:
        """Copy with one flat key changed (see :meth:`with_updates`)."""
        return self.with_updates(**{key: value})

    def get_param(self, key: str) -> object:
        """Value of one flat key (enums as their string value).

        Raises
        ------
        ParameterError
            Unknown key.
        """
        if key not in _OWNER:
            raise _unknown_key(key)
        value = getattr(getattr(self, _OWNER[key]), key)
        return value.value if isinstance(value, enum.Enum) else value

    def as_flat_dict(self) -> dict[str, object]:
        """All flat keys with JSON-able values, plus ``preset`` and ``bearing_name``."""
        out: dict[str, object] = {"preset": self.preset, "bearing_name": self.bearing.name}
        out.update({key: self.get_param(key) for key in param_keys()})
        return out

    def to_json(self) -> str:
        """The full parameter set as JSON (for bag metadata)."""
        return json.dumps(self.as_flat_dict(), sort_keys=True)

    @classmethod
    def from_flat_dict(cls, data: dict[str, object]) -> SimParams:
        """Inverse of :meth:`as_flat_dict` (round trip)."""
        data = dict(data)
        preset = str(data.pop("preset", "jis6306"))
        data.pop("bearing_name", None)
        return cls.from_preset(preset, **data)
