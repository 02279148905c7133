"""Study files: a declarative YAML description of a parameter study, as frozen dataclasses.

A study names a simulator model and preset, fixed parameters, the swept axes, the
simulation windows, what to keep per point and where to write the results::

    name: jis6306-speed-clearance
    model: ball_bearing            # ball_bearing | gas_journal
    preset: jis6306                # gas_journal: default
    seed: 0                        # per-point seeds derive from it
    fixed:                         # flat parameter keys of the model (SI units)
      eccentricity_m: 5.0e-5
    sweep:                         # axes; the first one varies fastest (continuation axis)
      - parameter: shaft_speed_hz
        grid: {from: 10.0, to: 60.0, steps: 51, spacing: linear}
      - parameter: radial_gap_m
        values: [0.0, 5.0e-6, 1.0e-5]
      - random: {samples: 20, seed: 7}         # joint random samples: one axis
        parameters:
          outer_waviness_pmax_m: {low: 0.0, high: 2.0e-6, distribution: uniform}
    simulation:
      transient_revolutions: 200   # discarded at the first point of a task
      continued_transient_revolutions: 100   # discarded at the following points
      kept_revolutions: 100        # section points and the analysed record
      samples_per_revolution: 64
      section: auto                # auto | keyphasor | cage (docs/model.md §5 section choice)
    keep:
      poincare: [disc_x, disc_y]   # coordinates (channel or <channel>_velocity)
      motion: true                 # analyzer motion type from the section
      lines: {channel: disc_x, count: 5}      # dominant spectral lines (or false)
      amplitude: [disc_x]          # mean, rms, min, max, peak-to-peak of the kept record
      diagnosis: false             # the analyzer's diagnosis (ball-bearing model only)
    execution:
      points_per_task: 8           # points per Dask task (continuation inside a task)
      continuation: true
    output: results/speed_clearance          # Parquet dataset, relative to the study file

Numbers may be written as YAML strings (PyYAML reads ``5e-6`` without a dot as a string).
Every error names the field by its dotted path (``sweep[0].grid.steps``).

Points are numbered with the first axis varying fastest; tasks are consecutive runs of
``points_per_task`` points along the first axis that never cross into the next line, so the
grouping (and with continuation every number) depends only on the study file.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rotorcm.apps.study.errors import StudyFileError
from rotorcm.apps.study.models import StudyModel, adapter
from rotorcm.errors import ParameterError, PresetError

__all__ = [
    "Distribution",
    "ExecutionSettings",
    "GridAxis",
    "KeepSpec",
    "LinesSpec",
    "ListAxis",
    "RandomAxis",
    "RandomRange",
    "Section",
    "SimulationSettings",
    "Spacing",
    "StudySpec",
    "load_study",
    "parse_study",
    "study_from_dict",
]

_MAX_POINTS = 50_000_000


class Spacing(enum.Enum):
    """Spacing of grid values."""

    LINEAR = "linear"
    LOG = "log"


class Distribution(enum.Enum):
    """Distribution of random samples."""

    UNIFORM = "uniform"
    LOG_UNIFORM = "log_uniform"


class Section(enum.Enum):
    """Poincaré section instants (docs/model.md §5)."""

    #: keyphasor (T_s) when an unbalance is present, else the cage/VC period (ball model)
    AUTO = "auto"
    #: once per shaft turn (keyphasor)
    KEYPHASOR = "keyphasor"
    #: once per ball pitch of the cage (T_vc; ball-bearing model only)
    CAGE = "cage"


# ---- small typed readers that name the field --------------------------------------------
class _Reader:
    """Field readers bound to one source name (for the messages)."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, value: object, allowed: str) -> StudyFileError:
        return StudyFileError(path, value, allowed, source=self.source)

    def mapping(self, path: str, value: object, keys: Sequence[str], *,
                required: Sequence[str] = ()) -> dict[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path, value, "a mapping with keys " + ", ".join(keys))
        for k in value:
            if k not in keys:
                where = f"{path}.{k}" if path else str(k)
                raise self.fail(where, "<unknown field>", "one of " + ", ".join(keys))
        for k in required:
            if k not in value:
                where = f"{path}.{k}" if path else k
                raise self.fail(where, "<missing>", "a value (required field)")
        return dict(value)

    def number(self, path: str, value: object, lo: float = -math.inf, hi: float = math.inf
               ) -> float:
        if isinstance(value, bool):
            raise self.fail(path, value, "a number")
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                raise self.fail(path, value, "a number") from None
        if not isinstance(value, int | float) or not math.isfinite(value):
            raise self.fail(path, value, "a finite number")
        if not lo <= value <= hi:
            raise self.fail(path, value, f"a number in [{lo:g}, {hi:g}]")
        return float(value)

    def integer(self, path: str, value: object, lo: int, hi: int = 2**62) -> int:
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                raise self.fail(path, value, f"an integer in [{lo}, {hi}]") from None
        if isinstance(value, bool) or not (isinstance(value, int) or (
                isinstance(value, float) and value.is_integer())):
            raise self.fail(path, value, f"an integer in [{lo}, {hi}]")
        if not lo <= int(value) <= hi:
            raise self.fail(path, value, f"an integer in [{lo}, {hi}]")
        return int(value)

    def boolean(self, path: str, value: object) -> bool:
        if not isinstance(value, bool):
            raise self.fail(path, value, "true | false")
        return value

    def text(self, path: str, value: object) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, value, "a non-empty string")
        return value.strip()

    def choice(self, path: str, value: object, enum_type: type[enum.Enum]) -> Any:
        try:
            return enum_type(value)
        except ValueError:
            raise self.fail(path, value, " | ".join(str(m.value) for m in enum_type)) from None

    def names(self, path: str, value: object, allowed: Sequence[str]) -> tuple[str, ...]:
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list | tuple):
            raise self.fail(path, value, "a list of " + ", ".join(allowed))
        for i, v in enumerate(value):
            if v not in allowed:
                raise self.fail(f"{path}[{i}]", v, "one of " + ", ".join(allowed))
        if len(set(value)) != len(value):
            raise self.fail(path, value, "distinct names")
        return tuple(value)


# ---- axes --------------------------------------------------------------------------------
@dataclass(frozen=True)
class GridAxis:
    """``steps`` values from ``start`` to ``stop`` (both included) of one parameter.

    Attributes
    ----------
    parameter : str
        Flat parameter key (SI unit of that key).
    start, stop : float
        First and last value.
    steps : int
        Number of values (≥ 1; 1 gives ``start``).
    spacing : Spacing
        Linear or logarithmic (log needs start, stop > 0).
    """

    parameter: str
    start: float
    stop: float
    steps: int
    spacing: Spacing = Spacing.LINEAR

    @property
    def parameters(self) -> tuple[str, ...]:
        """Parameters set by this axis."""
        return (self.parameter,)

    @property
    def length(self) -> int:
        """Number of values."""
        return self.steps

    def table(self) -> np.ndarray:
        """Values, shape (length, 1)."""
        if self.spacing is Spacing.LOG:
            vals = np.geomspace(self.start, self.stop, self.steps)
        else:
            vals = np.linspace(self.start, self.stop, self.steps)
        return vals.reshape(-1, 1)


@dataclass(frozen=True)
class ListAxis:
    """Explicit values of one parameter."""

    parameter: str
    values: tuple[float, ...]

    @property
    def parameters(self) -> tuple[str, ...]:
        """Parameters set by this axis."""
        return (self.parameter,)

    @property
    def length(self) -> int:
        """Number of values."""
        return len(self.values)

    def table(self) -> np.ndarray:
        """Values, shape (length, 1)."""
        return np.asarray(self.values, dtype=np.float64).reshape(-1, 1)


@dataclass(frozen=True)
class RandomRange:
    """Range of one randomly sampled parameter."""

    parameter: str
    low: float
    high: float
    distribution: Distribution = Distribution.UNIFORM


@dataclass(frozen=True)
class RandomAxis:
    """``samples`` joint random draws of several parameters (one axis), seeded.

    Draw ``i`` of parameter ``j`` is ``u[i, j]`` of ``numpy.random.default_rng(seed)
    .random((samples, n_parameters))`` mapped to the range (uniform, or uniform in the
    logarithm), so the values depend only on the study file.
    """

    samples: int
    seed: int
    ranges: tuple[RandomRange, ...]

    @property
    def parameters(self) -> tuple[str, ...]:
        """Parameters set by this axis."""
        return tuple(r.parameter for r in self.ranges)

    @property
    def length(self) -> int:
        """Number of samples."""
        return self.samples

    def table(self) -> np.ndarray:
        """Values, shape (samples, n_parameters)."""
        u = np.random.default_rng(self.seed).random((self.samples, len(self.ranges)))
        out = np.empty_like(u)
        for j, r in enumerate(self.ranges):
            if r.distribution is Distribution.LOG_UNIFORM:
                lo, hi = math.log(r.low), math.log(r.high)
                out[:, j] = np.exp(lo + (hi - lo) * u[:, j])
            else:
                out[:, j] = r.low + (r.high - r.low) * u[:, j]
        return out


Axis = GridAxis | ListAxis | RandomAxis


# ---- settings ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SimulationSettings:
    """Simulation windows of every point (revolutions of the shaft)."""

    transient_revolutions: int = 200
    continued_transient_revolutions: int = 200
    kept_revolutions: int = 100
    samples_per_revolution: int = 64
    section: Section = Section.AUTO


@dataclass(frozen=True)
class LinesSpec:
    """Dominant spectral lines of one coordinate: the ``count`` strongest peaks."""

    channel: str
    count: int = 5


@dataclass(frozen=True)
class KeepSpec:
    """What is stored per point."""

    poincare: tuple[str, ...]
    motion: bool = True
    lines: LinesSpec | None = None
    amplitude: tuple[str, ...] = ()
    diagnosis: bool = False


@dataclass(frozen=True)
class ExecutionSettings:
    """Task grouping (part of the study: it fixes the continuation, hence the numbers)."""

    points_per_task: int = 8
    continuation: bool = True


@dataclass(frozen=True)
class StudySpec:
    """A validated study (build with :func:`load_study` or :func:`parse_study`).

    Attributes
    ----------
    name : str
    model : StudyModel
    preset : str
    fixed : tuple of (key, value)
        Fixed flat parameters, in file order.
    axes : tuple of GridAxis | ListAxis | RandomAxis
        Swept axes; the first varies fastest and is the continuation axis.
    simulation : SimulationSettings
    keep : KeepSpec
    execution : ExecutionSettings
    output : pathlib.Path
        Results dataset (absolute, resolved against the study file's folder).
    seed : int
        Study seed; point ``k`` gets ``point_seed(k)``.
    source_text : str
        The study file as written (stored in the results' metadata).
    """

    name: str
    model: StudyModel
    preset: str
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[Axis, ...]
    simulation: SimulationSettings
    keep: KeepSpec
    execution: ExecutionSettings
    output: Path
    seed: int = 0
    source_text: str = field(default="", compare=False, repr=False)

    # ---- geometry of the study -------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per axis."""
        return tuple(a.length for a in self.axes)

    @property
    def n_points(self) -> int:
        """Total number of points."""
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def parameters(self) -> tuple[str, ...]:
        """Swept parameter names, axis by axis."""
        return tuple(p for a in self.axes for p in a.parameters)

    @property
    def tasks_per_line(self) -> int:
        """Tasks along one line of the first axis."""
        return -(-self.shape[0] // self.execution.points_per_task)

    @property
    def n_tasks(self) -> int:
        """Total number of tasks."""
        return self.tasks_per_line * (self.n_points // self.shape[0])

    def task_points(self, task_id: int) -> range:
        """Point ids of task ``task_id`` (consecutive along the first axis)."""
        n0, per = self.shape[0], self.execution.points_per_task
        line, block = divmod(task_id, self.tasks_per_line)
        first = line * n0 + block * per
        return range(first, line * n0 + min(n0, (block + 1) * per))

    def axis_indices(self, point_id: int) -> tuple[int, ...]:
        """Index along each axis of point ``point_id`` (first axis fastest)."""
        out = []
        for n in self.shape:
            point_id, i = divmod(point_id, n)
            out.append(i)
        return tuple(out)

    def point_seed(self, point_id: int) -> int:
        """Seed of point ``point_id`` (from the study seed only; 0 … 2³¹ − 1)."""
        ss = np.random.SeedSequence([self.seed, point_id])
        return int(ss.generate_state(1, dtype=np.uint32)[0] & 0x7FFFFFFF)

    def axis_tables(self) -> tuple[np.ndarray, ...]:
        """Value table of each axis, shape (length, n_parameters of the axis)."""
        return tuple(a.table() for a in self.axes)

    def point_values(self, point_id: int, tables: Sequence[np.ndarray] | None = None
                     ) -> dict[str, float]:
        """Swept parameter values of point ``point_id``."""
        tables = self.axis_tables() if tables is None else tables
        out: dict[str, float] = {}
        for axis, tab, i in zip(self.axes, tables, self.axis_indices(point_id), strict=True):
            for j, name in enumerate(axis.parameters):
                out[name] = float(tab[i, j])
        return out

    # ---- identity ------------------------------------------------------------------------
    def canonical(self) -> dict[str, Any]:
        """JSON-able dict of everything that determines the numbers (not ``output``)."""

        def conv(obj: Any) -> Any:
            if isinstance(obj, enum.Enum):
                return obj.value
            if isinstance(obj, tuple | list):
                return [conv(o) for o in obj]
            if hasattr(obj, "__dataclass_fields__"):
                return {"type": type(obj).__name__,
                        **{k: conv(getattr(obj, k)) for k in obj.__dataclass_fields__}}
            return obj

        return {"name": self.name, "model": self.model.value, "preset": self.preset,
                "seed": self.seed, "fixed": conv(self.fixed), "axes": conv(self.axes),
                "simulation": conv(self.simulation), "keep": conv(self.keep),
                "execution": conv(self.execution)}

    @property
    def digest(self) -> str:
        """SHA-256 of :meth:`canonical` (identifies the study in its results)."""
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


# ---- parsing -----------------------------------------------------------------------------
_TOP = ("name", "model", "preset", "seed", "fixed", "sweep", "simulation", "keep", "execution",
        "output")


def load_study(path: str | Path, *, output: str | Path | None = None) -> StudySpec:
    """Read and validate a study file.

    Parameters
    ----------
    path : str or Path
        YAML study file.
    output : str or Path, optional
        Override of the file's ``output`` (relative to the current directory).

    Returns
    -------
    StudySpec

    Raises
    ------
    StudyFileError
        Missing or unreadable file, YAML syntax error, or an invalid field (named).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise StudyFileError("file", str(p), f"a readable YAML file ({exc.strerror})",
                             source=str(p)) from None
    spec = parse_study(text, source=str(p), base_dir=p.resolve().parent)
    if output is not None:
        from dataclasses import replace

        spec = replace(spec, output=Path(output).resolve())
    return spec


def parse_study(text: str, *, source: str = "<string>", base_dir: str | Path = ".") -> StudySpec:
    """Validate a study given as YAML text (see the module docstring for the schema).

    Raises
    ------
    StudyFileError
        The first invalid field, named by its dotted path.
    """
    rd = _Reader(source)
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise rd.fail("<yaml>", str(exc).splitlines()[0], "valid YAML") from None
    return _from_doc(doc, text, source, base_dir)


def study_from_dict(doc: Mapping[str, Any], *, source: str = "<dict>",
                    base_dir: str | Path = ".") -> StudySpec:
    """Validate a study given as a mapping with the keys of a study file.

    For programs that build studies (e.g. ``rotorcm sweep`` from its arguments); the stored
    ``source_text`` is the mapping dumped as YAML, so the results carry a study file that
    :func:`load_study` reads back.

    Examples
    --------
    >>> spec = study_from_dict({"model": "ball_bearing", "output": "out",
    ...                         "sweep": [{"parameter": "shaft_speed_hz",
    ...                                    "values": [20.0, 30.0]}]})
    >>> spec.n_points, spec.parameters
    (2, ('shaft_speed_hz',))

    Raises
    ------
    StudyFileError
        The first invalid field, named by its dotted path.
    """
    plain = _plain(doc)
    if isinstance(plain, dict):
        plain = {"name": "study", **plain}
    text = yaml.safe_dump(plain, sort_keys=False)
    return _from_doc(yaml.safe_load(text), text, source, base_dir)


def _plain(obj: Any) -> Any:
    """Mappings, sequences and numpy scalars as plain YAML-able Python objects."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | np.ndarray):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _from_doc(doc: Any, text: str, source: str, base_dir: str | Path) -> StudySpec:
    rd = _Reader(source)
    top = rd.mapping("", doc, _TOP, required=("model", "sweep", "output"))
    model = rd.choice("model", top["model"], StudyModel)
    ad = adapter(model)
    preset = rd.text("preset", top.get("preset", ad.presets[0] if model is StudyModel
                                                   .GAS_JOURNAL else "jis6306"))
    if preset not in ad.presets:
        raise rd.fail("preset", preset, "one of " + ", ".join(ad.presets))
    name = rd.text("name", top.get("name", Path(source).stem or "study"))
    seed = rd.integer("seed", top.get("seed", 0), 0, 2**63 - 1)
    keys = ad.param_keys()

    fixed_raw = top.get("fixed") or {}
    if not isinstance(fixed_raw, Mapping):
        raise rd.fail("fixed", fixed_raw, "a mapping of parameter: value")
    fixed: dict[str, Any] = {}
    for k, v in fixed_raw.items():
        if k not in keys:
            raise rd.fail(f"fixed.{k}", "<unknown parameter>",
                          f"a parameter of model {model.value}: " + ", ".join(keys))
        fixed[str(k)] = v
    try:
        base = ad.base_params(preset, fixed)
    except (ParameterError, PresetError) as exc:
        bad = getattr(exc, "name", "")
        where = f"fixed.{bad}" if bad in fixed else "fixed"
        raise rd.fail(where, getattr(exc, "value", fixed), getattr(exc, "allowed", str(exc))
                      ) from None

    axes = _parse_axes(rd, top.get("sweep"), keys, fixed, base, ad, model)
    sim = _parse_simulation(rd, top.get("simulation") or {}, model)
    keep = _parse_keep(rd, top.get("keep") or {}, ad, model, sim)
    first_random = isinstance(axes[0], RandomAxis)
    ex = _parse_execution(rd, top.get("execution") or {}, axes[0].length,
                          default_continuation=not first_random)
    out = Path(rd.text("output", top["output"]))
    out = out if out.is_absolute() else (Path(base_dir) / out)
    spec = StudySpec(name=name, model=model, preset=preset, fixed=tuple(fixed.items()),
                     axes=axes, simulation=sim, keep=keep, execution=ex, output=out.resolve(),
                     seed=seed, source_text=text)
    if spec.n_points > _MAX_POINTS:
        raise rd.fail("sweep", f"{spec.n_points} points", f"at most {_MAX_POINTS} points")
    return spec


def _parse_axes(rd: _Reader, raw: object, keys: Sequence[str], fixed: Mapping[str, Any],
                base: Any, ad: Any, model: StudyModel) -> tuple[Axis, ...]:
    if not isinstance(raw, list) or not raw:
        raise rd.fail("sweep", raw, "a non-empty list of axes")
    axes: list[Axis] = []
    seen: set[str] = set()

    def check_param(path: str, name: object) -> str:
        if name not in keys:
            raise rd.fail(path, name if isinstance(name, str) else repr(name),
                          f"a parameter of model {model.value}: " + ", ".join(keys))
        if name in fixed:
            raise rd.fail(path, name, "a parameter that is not also in fixed")
        if name in seen:
            raise rd.fail(path, name, "a parameter swept by one axis only")
        if not ad.is_numeric_key(base, name):
            raise rd.fail(path, name, "a numeric parameter (enums and flags cannot be swept)")
        seen.add(str(name))
        return str(name)

    def check_value(path: str, name: str, value: float) -> None:
        v: object = value
        if ad.is_integer_key(base, name):
            if not float(value).is_integer():
                raise rd.fail(path, value, f"an integer (parameter {name} is an integer)")
            v = int(value)
        try:
            ad.with_updates(base, {name: v})
        except ParameterError as exc:
            raise rd.fail(path, value, f"{exc.allowed} (parameter {name})") from None

    for i, item in enumerate(raw):
        path = f"sweep[{i}]"
        if not isinstance(item, Mapping):
            raise rd.fail(path, item, "a mapping with parameter + grid | values, or random + "
                          "parameters")
        if "random" in item:
            ax = rd.mapping(path, item, ("random", "parameters"), required=("parameters",))
            rnd = rd.mapping(f"{path}.random", ax["random"], ("samples", "seed"),
                             required=("samples",))
            samples = rd.integer(f"{path}.random.samples", rnd["samples"], 1, _MAX_POINTS)
            rseed = rd.integer(f"{path}.random.seed", rnd.get("seed", 0), 0, 2**63 - 1)
            params = ax["parameters"]
            if not isinstance(params, Mapping) or not params:
                raise rd.fail(f"{path}.parameters", params,
                              "a non-empty mapping of parameter: {low, high}")
            ranges = []
            for name, rng_raw in params.items():
                ppath = f"{path}.parameters.{name}"
                pname = check_param(ppath, name)
                r = rd.mapping(ppath, rng_raw, ("low", "high", "distribution"),
                               required=("low", "high"))
                lo = rd.number(f"{ppath}.low", r["low"])
                hi = rd.number(f"{ppath}.high", r["high"])
                dist = rd.choice(f"{ppath}.distribution", r.get("distribution", "uniform"),
                                 Distribution)
                if not hi > lo:
                    raise rd.fail(f"{ppath}.high", hi, f"a number > low = {lo:g} (empty range)")
                if dist is Distribution.LOG_UNIFORM and lo <= 0:
                    raise rd.fail(f"{ppath}.low", lo, "> 0 for log_uniform")
                if ad.is_integer_key(base, pname):
                    raise rd.fail(ppath, pname, "a real-valued parameter (use values: for "
                                  "integers)")
                check_value(f"{ppath}.low", pname, lo)
                check_value(f"{ppath}.high", pname, hi)
                ranges.append(RandomRange(pname, lo, hi, dist))
            axes.append(RandomAxis(samples, rseed, tuple(ranges)))
            continue
        kinds = [k for k in ("grid", "values") if k in item]
        if len(kinds) != 1:
            raise rd.fail(path, dict(item), "exactly one of grid, values or random")
        ax = rd.mapping(path, item, ("parameter", kinds[0]), required=("parameter",))
        pname = check_param(f"{path}.parameter", ax["parameter"])
        if kinds[0] == "grid":
            g = rd.mapping(f"{path}.grid", ax["grid"], ("from", "to", "steps", "spacing"),
                           required=("from", "to", "steps"))
            start = rd.number(f"{path}.grid.from", g["from"])
            stop = rd.number(f"{path}.grid.to", g["to"])
            steps = rd.integer(f"{path}.grid.steps", g["steps"], 1, _MAX_POINTS)
            spacing = rd.choice(f"{path}.grid.spacing", g.get("spacing", "linear"), Spacing)
            if steps > 1 and start == stop:
                raise rd.fail(f"{path}.grid.to", stop, f"≠ from = {start:g} when steps > 1 "
                              "(empty range)")
            if spacing is Spacing.LOG and (start <= 0 or stop <= 0):
                raise rd.fail(f"{path}.grid.from", start, "> 0 (and to > 0) for log spacing")
            axis: Axis = GridAxis(pname, start, stop, steps, spacing)
            for j, v in enumerate(axis.table()[:, 0]):
                where = f"{path}.grid.from" if j == 0 else (
                    f"{path}.grid.to" if j == steps - 1 else f"{path}.grid[{j}]")
                check_value(where, pname, float(v))
        else:
            vals = ax["values"]
            if not isinstance(vals, list) or not vals:
                raise rd.fail(f"{path}.values", vals, "a non-empty list of numbers (empty range)")
            nums = tuple(rd.number(f"{path}.values[{j}]", v) for j, v in enumerate(vals))
            if len(set(nums)) != len(nums):
                raise rd.fail(f"{path}.values", list(vals), "distinct values")
            for j, v in enumerate(nums):
                check_value(f"{path}.values[{j}]", pname, v)
            axis = ListAxis(pname, nums)
        axes.append(axis)
    return tuple(axes)


def _parse_simulation(rd: _Reader, raw: object, model: StudyModel) -> SimulationSettings:
    fields_ = ("transient_revolutions", "continued_transient_revolutions", "kept_revolutions",
               "samples_per_revolution", "section")
    s = rd.mapping("simulation", raw, fields_)
    d = SimulationSettings()
    tr = rd.integer("simulation.transient_revolutions",
                    s.get("transient_revolutions", d.transient_revolutions), 0, 10**7)
    ctr = rd.integer("simulation.continued_transient_revolutions",
                     s.get("continued_transient_revolutions", tr), 0, 10**7)
    kept = rd.integer("simulation.kept_revolutions",
                      s.get("kept_revolutions", d.kept_revolutions), 4, 10**7)
    spr = rd.integer("simulation.samples_per_revolution",
                     s.get("samples_per_revolution", d.samples_per_revolution), 8, 100_000)
    sec = rd.choice("simulation.section", s.get("section", "auto"), Section)
    if sec is Section.CAGE and model is not StudyModel.BALL_BEARING:
        raise rd.fail("simulation.section", sec.value, "auto | keyphasor for model "
                      f"{model.value} (no cage)")
    return SimulationSettings(tr, ctr, kept, spr, sec)


def _parse_keep(rd: _Reader, raw: object, ad: Any, model: StudyModel,
                sim: SimulationSettings) -> KeepSpec:
    s = rd.mapping("keep", raw, ("poincare", "motion", "lines", "amplitude", "diagnosis"))
    coords = (*ad.channels, *(f"{c}_velocity" for c in ad.channels))
    poincare = rd.names("keep.poincare", s.get("poincare", [ad.channels[0]]), coords)
    if not poincare:
        raise rd.fail("keep.poincare", [], "at least one coordinate")
    motion = rd.boolean("keep.motion", s.get("motion", True))
    if motion and sim.kept_revolutions < 32:
        raise rd.fail("simulation.kept_revolutions", sim.kept_revolutions,
                      "≥ 32 when keep.motion is true (motion classification)")
    lines_raw = s.get("lines", False)
    lines = None
    if lines_raw is not False and lines_raw is not None:
        if lines_raw is True:
            lines_raw = {}
        lr = rd.mapping("keep.lines", lines_raw, ("channel", "count"))
        ch = lr.get("channel", poincare[0])
        if ch not in coords:
            raise rd.fail("keep.lines.channel", ch, "one of " + ", ".join(coords))
        lines = LinesSpec(ch, rd.integer("keep.lines.count", lr.get("count", 5), 1, 1000))
    amplitude = rd.names("keep.amplitude", s.get("amplitude", []), coords)
    diagnosis = rd.boolean("keep.diagnosis", s.get("diagnosis", False))
    if diagnosis and model is not StudyModel.BALL_BEARING:
        raise rd.fail("keep.diagnosis", True, "false for model "
                      f"{model.value} (the analyzer diagnoses rolling bearings)")
    return KeepSpec(poincare, motion, lines, amplitude, diagnosis)


def _parse_execution(rd: _Reader, raw: object, first_len: int, *,
                     default_continuation: bool) -> ExecutionSettings:
    s = rd.mapping("execution", raw, ("points_per_task", "continuation"))
    per = rd.integer("execution.points_per_task", s.get("points_per_task", min(8, first_len)),
                     1, 100_000)
    cont = rd.boolean("execution.continuation", s.get("continuation", default_continuation))
    return ExecutionSettings(min(per, first_len), cont)
