"""Any bearing: a preset name, a catalogue designation or a TOML file, resolved to one geometry.

``--bearing`` (CLI) and the analyzer node's ``bearing`` parameter take a *bearing spec*:

1. a preset name (``rotorcm/presets/<name>.toml``, e.g. ``jis6306``, ``skf6205``);
2. a designation of the shipped deep-groove catalogue (``6200`` ... ``6210``, ``6300`` ...
   ``6310``), the data file ``rotorcm/data/deep_groove_ball_bearings.csv`` (data, never code:
   boundary dimensions after ISO 15, ball complement, pitch diameter, and the source of each
   per row, assumptions marked ``[A]``);
3. a path to a TOML file of the preset layout: a ``[bearing]`` table with the keys of
   :class:`~rotorcm.bearings.BearingGeometry` (``n_balls``, ``inner_race_contact_diameter_m``,
   ``outer_race_contact_diameter_m``, ``contact_angle_rad``, ...), or, in place of the two
   contact diameters, the catalogue pair ``ball_diameter_m`` and ``pitch_diameter_m``. Other
   tables (``[rotor]``, ``[faults]``) are allowed and ignored here.

The defect frequencies follow from the geometry (Harris & Kotzalas [1]_, docs/model.md §1.2):
FTF/f_s = (1 − (Db/Dp) cos α)/2, BPFO = Nb·FTF, BPFI = Nb (f_s − FTF),
BSF/f_s = (Dp/(2 Db))(1 − (Db/Dp)² cos² α).

References
----------
.. [1] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., CRC Press (2006),
   vol. 1, ch. 8 (kinematic speeds of a ball bearing with a fixed outer ring).
.. [2] ISO 15:2017, Rolling bearings — Radial bearings — Boundary dimensions, general plan.
"""

from __future__ import annotations

import csv
import io
import math
import os
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from rotorcm.bearings import BearingGeometry, available_presets, load_preset
from rotorcm.errors import ParameterError, PresetError
from rotorcm.paramspec import closest_names
from rotorcm.validation import check_int, check_range

__all__ = [
    "CATALOGUE_FILE",
    "FORMULA_SOURCE",
    "GEOMETRY_KEY",
    "CatalogueEntry",
    "ResolvedBearing",
    "bearing_orders",
    "catalogue",
    "catalogue_entry",
    "geometry_from_metadata",
    "load_bearing",
    "load_bearing_file",
    "resolve_bearing",
]

#: package-relative path of the deep-groove catalogue (CSV, '#' comment lines)
CATALOGUE_FILE = "data/deep_groove_ball_bearings.csv"
#: where the defect-frequency formulas come from (printed by ``rotorcm bearing show``)
FORMULA_SOURCE = ("pure rolling, outer ring fixed: Harris & Kotzalas, Rolling Bearing Analysis "
                  "5th ed. (2006) ch. 8; docs/model.md 1.2")

_MM = 1e-3
_COLUMNS = ("designation", "bore_mm", "outside_diameter_mm", "width_mm", "n_balls",
            "ball_diameter_mm", "pitch_diameter_mm", "contact_angle_deg", "dimensions_source",
            "balls_source", "pitch_source")
#: keys of a TOML [bearing] table: the BearingGeometry fields, or the ball/pitch pair
_GEOMETRY_KEYS = frozenset(BearingGeometry.__dataclass_fields__) - {"name"}
_BALL_PITCH = ("ball_diameter_m", "pitch_diameter_m")
_CONTACT = ("inner_race_contact_diameter_m", "outer_race_contact_diameter_m")


@dataclass(frozen=True, slots=True)
class CatalogueEntry:
    """One row of the deep-groove catalogue (SI units; the file holds mm and degrees).

    Attributes
    ----------
    designation : str
        Basic designation (``6205``).
    bore_m, outside_diameter_m, width_m : float
        Boundary dimensions d, D, B after ISO 15 (m).
    n_balls : int
        Number of balls Nb.
    ball_diameter_m, pitch_diameter_m : float
        Ball diameter Db and pitch (ball-centre) diameter Dp (m), d < Dp − Db, Dp + Db < D.
    contact_angle_rad : float
        Contact angle α (rad).
    dimensions_source, balls_source, pitch_source : str
        Where each group of values comes from; ``[A]`` marks an assumption, ``[D]`` a
        derived value.
    """

    designation: str
    bore_m: float
    outside_diameter_m: float
    width_m: float
    n_balls: int
    ball_diameter_m: float
    pitch_diameter_m: float
    contact_angle_rad: float
    dimensions_source: str
    balls_source: str
    pitch_source: str

    def __post_init__(self) -> None:
        check_range("bore_m", self.bore_m, 0.0, 10.0, lo_open=True)
        check_range("outside_diameter_m", self.outside_diameter_m, self.bore_m, 10.0,
                    lo_open=True)
        check_range("width_m", self.width_m, 0.0, 10.0, lo_open=True)
        check_int("n_balls", self.n_balls, 3, 100)
        section = 0.5 * (self.outside_diameter_m - self.bore_m)
        check_range("ball_diameter_m", self.ball_diameter_m, 0.0, section, lo_open=True,
                    hi_open=True)
        check_range("pitch_diameter_m", self.pitch_diameter_m,
                    self.bore_m + self.ball_diameter_m, self.outside_diameter_m
                    - self.ball_diameter_m, lo_open=True, hi_open=True)
        check_range("contact_angle_rad", self.contact_angle_rad, 0.0, math.pi / 2,
                    hi_open=True)

    def geometry(self) -> BearingGeometry:
        """The kinematic geometry (contact diameters Dp ∓ Db; Hertz constant and radial gap
        keep the BearingGeometry defaults: the catalogue gives neither)."""
        return BearingGeometry.from_ball_and_pitch(
            n_balls=self.n_balls, ball_diameter_m=self.ball_diameter_m,
            pitch_diameter_m=self.pitch_diameter_m, contact_angle_rad=self.contact_angle_rad,
            name=self.designation,
            description=(f"deep-groove ball bearing {self.designation} (d {self.bore_m / _MM:g} "
                         f"mm, D {self.outside_diameter_m / _MM:g} mm, B "
                         f"{self.width_m / _MM:g} mm), rotorcm catalogue"))

    def as_dict(self) -> dict[str, object]:
        """Fields by name (for JSON)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _parse_catalogue(text: str, where: str) -> dict[str, CatalogueEntry]:
    rows = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    reader = csv.DictReader(io.StringIO("\n".join(rows)))
    if tuple(reader.fieldnames or ()) != _COLUMNS:
        msg = f"{where}: columns {reader.fieldnames} differ from {', '.join(_COLUMNS)}"
        raise PresetError(msg)
    out: dict[str, CatalogueEntry] = {}
    for k, row in enumerate(reader, start=2):
        try:
            entry = CatalogueEntry(
                designation=row["designation"].strip(),
                bore_m=float(row["bore_mm"]) * _MM,
                outside_diameter_m=float(row["outside_diameter_mm"]) * _MM,
                width_m=float(row["width_mm"]) * _MM,
                n_balls=int(row["n_balls"]),
                ball_diameter_m=float(row["ball_diameter_mm"]) * _MM,
                pitch_diameter_m=float(row["pitch_diameter_mm"]) * _MM,
                contact_angle_rad=math.radians(float(row["contact_angle_deg"])),
                dimensions_source=row["dimensions_source"].strip(),
                balls_source=row["balls_source"].strip(),
                pitch_source=row["pitch_source"].strip())
        except (TypeError, ValueError, AttributeError) as exc:  # ParameterError included
            msg = f"{where}: data row {k} ({row.get('designation')}): {exc}"
            raise PresetError(msg) from None
        if entry.designation in out:
            msg = f"{where}: designation {entry.designation} appears twice"
            raise PresetError(msg)
        out[entry.designation] = entry
    return out


@lru_cache(maxsize=1)
def _catalogue() -> dict[str, CatalogueEntry]:
    text = resources.files("rotorcm").joinpath(CATALOGUE_FILE).read_text("utf-8")
    return _parse_catalogue(text, f"rotorcm/{CATALOGUE_FILE}")


def catalogue() -> list[CatalogueEntry]:
    """The shipped deep-groove catalogue, in file order."""
    return list(_catalogue().values())


def catalogue_entry(designation: str) -> CatalogueEntry:
    """The catalogue row of ``designation``.

    Raises
    ------
    PresetError
        Not in the catalogue (lists the designations).
    """
    try:
        return _catalogue()[designation]
    except KeyError:
        msg = (f"bearing {designation!r} is not in the catalogue: "
               f"{', '.join(_catalogue())}")
        raise PresetError(msg) from None


@dataclass(frozen=True, slots=True)
class ResolvedBearing:
    """A bearing spec resolved: the geometry, what the spec was, where the data came from.

    Attributes
    ----------
    geometry : BearingGeometry
    kind : str
        ``"preset"``, ``"catalogue"`` or ``"file"``.
    source : str
        Human-readable origin (preset file, catalogue row sources, TOML path).
    entry : CatalogueEntry or None
        The catalogue row (kind ``"catalogue"``).
    """

    geometry: BearingGeometry
    kind: str
    source: str
    entry: CatalogueEntry | None = None


def _looks_like_path(spec: str) -> bool:
    return spec.lower().endswith(".toml") or os.sep in spec or "/" in spec


def _unknown(spec: str) -> PresetError:
    names = [*available_presets(), *_catalogue()]
    near = closest_names(spec, names)
    hint = f" (did you mean {', '.join(near)}?)" if near else ""
    presets = ", ".join(available_presets())
    msg = (f"unknown bearing preset {spec!r}{hint}: give a preset ({presets}),"
           f" a catalogue designation ({', '.join(_catalogue())}) or the path of a TOML file "
           "with a [bearing] table")
    return PresetError(msg)


def _table_value(key: str, value: object, where: str) -> object:
    """A TOML value checked for its type (the ranges are checked by BearingGeometry)."""
    if key == "description":
        if not isinstance(value, str):
            raise ParameterError(key, value, f"a string ({where})")
        return value
    if key == "n_balls":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(key, value, f"an integer number of balls in [3, 100] ({where})")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(key, value, f"a real number in SI units ({where})")
    return float(value)


def load_bearing_file(path: str | os.PathLike[str]) -> BearingGeometry:
    """Geometry from the ``[bearing]`` table of a TOML file of the preset layout.

    Parameters
    ----------
    path : path
        The TOML file; the geometry is named after its stem.

    Returns
    -------
    BearingGeometry

    Raises
    ------
    PresetError
        Missing or unreadable file, invalid TOML (line and column), no ``[bearing]`` table,
        an unknown key (closest valid keys suggested), a missing key, or both geometry forms.
    ParameterError
        A value of the wrong type or out of range (names the key, the value and the range).
    """
    p = Path(path)
    if not p.is_file():
        msg = f"no such bearing file: {p}"
        raise PresetError(msg)
    try:
        table = tomllib.loads(p.read_text("utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"cannot read bearing file {p}: {exc}"
        raise PresetError(msg) from None
    except tomllib.TOMLDecodeError as exc:
        msg = f"bearing file {p} is not valid TOML: {exc}"
        raise PresetError(msg) from None
    where = f"[bearing] of {p}"
    section = table.get("bearing")
    if not isinstance(section, dict):
        msg = (f"bearing file {p} has no [bearing] table (keys n_balls and "
               f"{' + '.join(_CONTACT)} or {' + '.join(_BALL_PITCH)})")
        raise PresetError(msg)
    valid = _GEOMETRY_KEYS | set(_BALL_PITCH)
    for key in section:
        if key not in valid:
            near = closest_names(key, valid)
            hint = f"did you mean {', '.join(near)}? " if near else ""
            msg = (f"unknown key {key!r} in {where}: {hint}valid keys are "
                   f"{', '.join(sorted(valid))}")
            raise PresetError(msg)
    values = {k: _table_value(k, v, where) for k, v in section.items()}
    has_pair = [k for k in _BALL_PITCH if k in values]
    has_contact = [k for k in _CONTACT if k in values]
    if has_pair and has_contact:
        msg = (f"{where} gives both {', '.join(has_contact)} and {', '.join(has_pair)}: give "
               "the contact diameters or the ball and pitch diameters, not both")
        raise PresetError(msg)
    wanted = ("n_balls", *(_BALL_PITCH if has_pair else _CONTACT))
    missing = [k for k in wanted if k not in values]
    if missing:
        msg = f"{where} lacks the key {', '.join(missing)} (required: {', '.join(wanted)})"
        raise PresetError(msg)
    try:
        if has_pair:
            ball, pitch = (values.pop(k) for k in _BALL_PITCH)
            return BearingGeometry.from_ball_and_pitch(
                name=p.stem, ball_diameter_m=ball, pitch_diameter_m=pitch,  # type: ignore[arg-type]
                **values)  # type: ignore[arg-type]
        return BearingGeometry(name=p.stem, **values)  # type: ignore[arg-type]
    except ParameterError as exc:
        raise ParameterError(exc.name, exc.value, f"{exc.allowed} ({where})") from None


def resolve_bearing(spec: str) -> ResolvedBearing:
    """Resolve a bearing spec: preset name, then catalogue designation, then TOML path.

    Raises
    ------
    PresetError
        Unknown name that is no file (lists presets and designations), or a bad file.
    ParameterError
        A value of a TOML file out of range or of the wrong type.
    """
    spec = str(spec).strip()
    if spec in available_presets():
        return ResolvedBearing(load_preset(spec), "preset", f"rotorcm/presets/{spec}.toml")
    if spec in _catalogue():
        entry = _catalogue()[spec]
        src = (f"rotorcm catalogue: dimensions {entry.dimensions_source}; balls "
               f"{entry.balls_source}; pitch {entry.pitch_source}")
        return ResolvedBearing(entry.geometry(), "catalogue", src, entry)
    if _looks_like_path(spec) or Path(spec).is_file():
        return ResolvedBearing(load_bearing_file(spec), "file", str(Path(spec).resolve()))
    raise _unknown(spec)


def load_bearing(spec: str) -> BearingGeometry:
    """The geometry of a bearing spec (see :func:`resolve_bearing`)."""
    return resolve_bearing(spec).geometry


def bearing_orders(geometry: BearingGeometry) -> dict[str, float]:
    """Defect frequencies per Hz of shaft speed (orders): ``FTF``, ``BPFO``, ``BPFI``, ``BSF``."""
    f = geometry.frequencies(1.0)
    return {"FTF": f.ftf_hz, "BPFO": f.bpfo_hz, "BPFI": f.bpfi_hz, "BSF": f.bsf_hz}


#: key of the resolved geometry in import metadata (``BearingGeometry.as_dict()``)
GEOMETRY_KEY = "bearing_geometry"


def geometry_from_metadata(meta: dict[str, object]) -> BearingGeometry | None:
    """The bearing a bag's metadata dict records (None when it names none).

    The stored geometry (``bearing_geometry``, written by ``rotorcm import``, so a bag stays
    readable without the user's TOML file) wins over the spec string ``bearing``.

    Raises
    ------
    PresetError, ParameterError
        The stored geometry or spec is not usable.
    """
    stored = meta.get(GEOMETRY_KEY)
    if isinstance(stored, dict):
        fields = BearingGeometry.__dataclass_fields__
        unknown = sorted(set(stored) - set(fields))
        if unknown:
            msg = f"stored {GEOMETRY_KEY} has unknown keys {', '.join(unknown)}"
            raise PresetError(msg)
        return BearingGeometry(**stored)  # type: ignore[arg-type]
    name = meta.get("bearing")
    return load_bearing(name) if isinstance(name, str) else None


def bearing_of_record(spec: str | None, custom: dict[str, object]
                      ) -> tuple[BearingGeometry, str, str]:
    """``(geometry, name, source)`` of a recorded bag: ``spec`` (a preset, catalogue
    designation or TOML file) when given, else the bag's ``custom_data`` (the geometry stored
    by ``rotorcm import``, else the preset or spec it names), else ``jis6306``.

    Raises
    ------
    PresetError
        ``spec`` (or the name in the bag) is no preset, designation or readable file.
    """
    if spec:
        return load_bearing(spec), spec, "--bearing"
    for key, value in custom.items():
        if isinstance(value, dict):
            stored = geometry_from_metadata(value)
            if stored is not None:
                return stored, str(value.get("bearing") or stored.name), f"custom_data {key}"
            name = value.get("bearing_preset")
            if isinstance(name, str):
                return load_bearing(name), name, f"custom_data {key}"
    return load_bearing("jis6306"), "jis6306", "default"
