"""Rolling-bearing geometry, presets and kinematic (defect) frequencies.

One source of truth for simulator and analyzer. Presets are data files in
``rotorcm/presets/<name>.toml`` (section ``[bearing]``).

Kinematics (pure rolling, outer ring fixed, contact angle α), SPEC §1.2 and
Harris, *Rolling Bearing Analysis*:

- FTF  = (f_s/2)(1 − (Db/Dp) cos α) = f_s r/(r+R)         (cage)
- BPFO = Nb · FTF  (= f_vc, the varying-compliance frequency)
- BPFI = (Nb f_s/2)(1 + (Db/Dp) cos α) = Nb (f_s − FTF)
- BSF  = (Dp f_s/(2 Db))(1 − (Db/Dp)² cos² α)            (ball spin rel. to cage)

with r, R the inner/outer race contact diameters (Db = (R − r)/2, Dp = (R + r)/2).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass
from importlib import resources

from rotorcm.errors import PresetError
from rotorcm.paramspec import Range
from rotorcm.validation import check_range

__all__ = [
    "GEOMETRY_RANGES",
    "BearingGeometry",
    "DefectFrequencies",
    "available_presets",
    "load_preset",
    "load_preset_table",
]


@dataclass(frozen=True, slots=True)
class DefectFrequencies:
    """Kinematic frequencies of a bearing at one shaft speed (all in Hz)."""

    shaft_hz: float
    ftf_hz: float
    bpfo_hz: float
    bpfi_hz: float
    bsf_hz: float

    @property
    def vc_hz(self) -> float:
        """Varying-compliance frequency f_vc = Nb·FTF (= BPFO for a fixed outer ring) (Hz)."""
        return self.bpfo_hz

    def as_dict(self) -> dict[str, float]:
        """Frequencies by label: ``1X``, ``FTF``, ``BPFO``, ``BPFI``, ``BSF``, ``2BSF``, ``VC``."""
        return {
            "1X": self.shaft_hz,
            "FTF": self.ftf_hz,
            "BPFO": self.bpfo_hz,
            "BPFI": self.bpfi_hz,
            "BSF": self.bsf_hz,
            "2BSF": 2.0 * self.bsf_hz,
            "VC": self.vc_hz,
        }


#: ranges of the numeric geometry fields (checked in ``BearingGeometry.__post_init__``, exposed
#: as parameter descriptor ranges); the outer race diameter must also exceed the inner one
GEOMETRY_RANGES: dict[str, Range] = {
    "n_balls": Range(3, 100, integer=True),
    "inner_race_contact_diameter_m": Range(0.0, 10.0, lo_open=True),
    "outer_race_contact_diameter_m": Range(0.0, 10.0, lo_open=True),
    "contact_angle_rad": Range(0.0, math.pi / 2, hi_open=True),
    "hertz_constant_n_per_m1_5": Range(0.0, 1e14, lo_open=True),
    "radial_gap_m": Range(0.0, 1e-3),
}


@dataclass(frozen=True, slots=True)
class BearingGeometry:
    """Geometry of a radial ball bearing (SI units).

    Parameters
    ----------
    name : str
        Preset name or ``"custom"``.
    n_balls : int
        Number of balls Nb (≥ 3).
    inner_race_contact_diameter_m : float
        Ball-track diameter on the inner ring, ``r`` of SPEC §1.1 (m).
    outer_race_contact_diameter_m : float
        Ball-track diameter on the outer ring, ``R`` (m), > inner.
    contact_angle_rad : float
        Contact angle α (rad), in [0, π/2).
    hertz_constant_n_per_m1_5 : float
        Load–deflection constant Kb of one ball, inner and outer contact in series (N/m^1.5).
    radial_gap_m : float
        Per-ball radial gap γ0 with the journal centred (m); catalogue clearance Cr = 2 γ0.
    description : str
        Free text.
    """

    name: str
    n_balls: int
    inner_race_contact_diameter_m: float
    outer_race_contact_diameter_m: float
    contact_angle_rad: float = 0.0
    hertz_constant_n_per_m1_5: float = 13.34e9
    radial_gap_m: float = 20e-6
    description: str = ""

    def __post_init__(self) -> None:
        for key, rng in GEOMETRY_RANGES.items():
            rng.check(key, getattr(self, key))
        r = self.inner_race_contact_diameter_m
        check_range("outer_race_contact_diameter_m", self.outer_race_contact_diameter_m,
                    r, 10.0, lo_open=True)

    @classmethod
    def from_ball_and_pitch(
        cls,
        *,
        n_balls: int,
        ball_diameter_m: float,
        pitch_diameter_m: float,
        contact_angle_rad: float = 0.0,
        name: str = "custom",
        **kwargs: float,
    ) -> BearingGeometry:
        """Build from catalogue ball diameter Db and pitch diameter Dp (m)."""
        check_range("ball_diameter_m", ball_diameter_m, 0.0, 1.0, lo_open=True)
        check_range("pitch_diameter_m", pitch_diameter_m, ball_diameter_m, 10.0, lo_open=True)
        return cls(
            name=name,
            n_balls=n_balls,
            inner_race_contact_diameter_m=pitch_diameter_m - ball_diameter_m,
            outer_race_contact_diameter_m=pitch_diameter_m + ball_diameter_m,
            contact_angle_rad=contact_angle_rad,
            **kwargs,
        )

    @property
    def ball_diameter_m(self) -> float:
        """Db = (R − r)/2 (m)."""
        return 0.5 * (self.outer_race_contact_diameter_m - self.inner_race_contact_diameter_m)

    @property
    def pitch_diameter_m(self) -> float:
        """Dp = (R + r)/2 (m)."""
        return 0.5 * (self.outer_race_contact_diameter_m + self.inner_race_contact_diameter_m)

    @property
    def cage_ratio(self) -> float:
        """FTF/f_s = (1 − (Db/Dp) cos α)/2 (= r/(r+R) for α = 0)."""
        return 0.5 * (1.0 - self.ball_diameter_m / self.pitch_diameter_m
                      * math.cos(self.contact_angle_rad))

    @property
    def ball_spin_ratio(self) -> float:
        """BSF/f_s = (Dp/(2 Db))(1 − (Db/Dp)² cos² α)."""
        g = self.ball_diameter_m / self.pitch_diameter_m * math.cos(self.contact_angle_rad)
        return self.pitch_diameter_m / (2.0 * self.ball_diameter_m) * (1.0 - g * g)

    def frequencies(self, shaft_hz: float) -> DefectFrequencies:
        """Kinematic frequencies at shaft speed ``shaft_hz`` (Hz)."""
        fs = float(shaft_hz)
        ftf = self.cage_ratio * fs
        return DefectFrequencies(
            shaft_hz=fs,
            ftf_hz=ftf,
            bpfo_hz=self.n_balls * ftf,
            bpfi_hz=self.n_balls * (fs - ftf),
            bsf_hz=self.ball_spin_ratio * fs,
        )

    def as_dict(self) -> dict[str, object]:
        """Plain dict of the fields (for bag metadata / JSON)."""
        return asdict(self)


def available_presets() -> list[str]:
    """Names of the preset files shipped in ``rotorcm/presets`` (sorted)."""
    files = resources.files("rotorcm").joinpath("presets").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def load_preset_table(name: str) -> dict[str, dict[str, object]]:
    """Whole preset file as nested dicts (sections ``bearing``, ``rotor``, ...).

    Raises
    ------
    PresetError
        Unknown preset; the message lists the valid ones.
    """
    names = available_presets()
    if name not in names:
        msg = f"unknown preset {name!r}: valid presets are {', '.join(names)}"
        raise PresetError(msg)
    text = resources.files("rotorcm").joinpath("presets", f"{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


def load_preset(name: str, **overrides: object) -> BearingGeometry:
    """Bearing geometry of preset ``name``, optionally with fields overridden.

    Raises
    ------
    PresetError
        Unknown preset or unknown override key (lists valid keys).
    """
    table = dict(load_preset_table(name).get("bearing", {}))
    valid = set(BearingGeometry.__dataclass_fields__) - {"name"}
    for key in overrides:
        if key not in valid:
            msg = f"unknown bearing key {key!r}: valid keys are {', '.join(sorted(valid))}"
            raise PresetError(msg)
    table.update(overrides)
    return BearingGeometry(name=name, **table)  # type: ignore[arg-type]
