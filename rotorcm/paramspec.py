"""Description of one user-facing parameter (name, default, unit, range), no ROS.

Core modules describe their parameters with :class:`ParamSpec`; the ROS shell turns
them into parameter declarations with descriptors (:mod:`rotorcm.ros.params`) and the
CLI into help text. A value is checked against its spec by :func:`check_value` (type,
range, choices), the same check at start-up (overrides) and at run time (parameter
sets), so a range is written once: in the core's :class:`Range` table or field metadata.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from rotorcm.errors import ParameterError
from rotorcm.validation import check_int, check_range

__all__ = [
    "PROTECTED_REASON",
    "ParamSpec",
    "Range",
    "allowed_text",
    "check_changes",
    "check_value",
    "closest_names",
    "describe_change",
    "renamed",
    "specs_from_dataclass",
]

#: ``allowed`` text of a run-time set of a protected parameter without the permission
PROTECTED_REASON = ("set at start-up only: alarm thresholds and baselines are read-only at "
                    "run time unless the node is started with allow_runtime_reconfigure:=true")


@dataclass(frozen=True, slots=True)
class Range:
    """A validation interval: the one place a parameter's bounds are written.

    Parameters
    ----------
    lo, hi : float
        Bounds (inclusive unless ``lo_open`` / ``hi_open``); integers for ``integer``.
    lo_open, hi_open : bool
        Exclude the bound.
    integer : bool
        The value must be an integer in ``[lo, hi]``.
    """

    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def check(self, name: str, value: object) -> float | int:
        """Return the value (``int`` or ``float``) if it lies in the range, else raise
        :class:`~rotorcm.errors.ParameterError` naming ``name``, the value and the range."""
        if self.integer:
            return check_int(name, value, int(self.lo), int(self.hi))  # type: ignore[arg-type]
        return check_range(name, value, self.lo, self.hi, lo_open=self.lo_open,  # type: ignore[arg-type]
                           hi_open=self.hi_open)

    @property
    def text(self) -> str:
        """``[lo, hi]`` / ``(lo, hi]`` ... as in the error messages."""
        if self.integer:
            return f"integer in [{int(self.lo)}, {int(self.hi)}]"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        return f"{left}{self.lo:g}, {self.hi:g}{right}"


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One parameter: name, default, description, unit, optional range, read-only.

    ``lo``/``hi`` bound numeric values (closed unless ``lo_open``/``hi_open``); ``choices``
    lists the allowed strings; ``read_only`` parameters are set at start-up only;
    ``protected`` ones (alarm thresholds, baselines) only when the node allows run-time
    reconfiguration.
    """

    name: str
    default: Any
    description: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    read_only: bool = False
    choices: tuple[str, ...] = ()
    lo_open: bool = False
    hi_open: bool = False
    protected: bool = False

    @classmethod
    def ranged(cls, name: str, default: Any, description: str, unit: str, rng: Range,
               **kwargs: Any) -> ParamSpec:
        """Spec whose bounds are those of a core :class:`Range` (one source of truth)."""
        return cls(name, default, description, unit, lo=rng.lo, hi=rng.hi, lo_open=rng.lo_open,
                   hi_open=rng.hi_open, **kwargs)


def _kind(spec: ParamSpec) -> type:
    d = spec.default
    for t in (bool, int, float, str):
        if isinstance(d, t):
            return t
    return type(d)


def allowed_text(spec: ParamSpec) -> str:
    """Human-readable allowed values of ``spec`` (as in :class:`ParameterError`)."""
    kind = _kind(spec)
    if kind is bool:
        return "true | false"
    if spec.choices:
        return " | ".join(spec.choices)
    if kind is str:
        return "a string"
    lo = -math.inf if spec.lo is None else spec.lo
    hi = math.inf if spec.hi is None else spec.hi
    if kind is int:
        return f"integer in [{lo:g}, {hi:g}]"
    left = "(" if spec.lo_open or lo == -math.inf else "["
    right = ")" if spec.hi_open or hi == math.inf else "]"
    return f"{left}{lo:g}, {hi:g}{right}"


def check_value(spec: ParamSpec, value: object) -> Any:
    """Validate and coerce ``value`` for ``spec``; return the value to store.

    An integer given for a floating-point parameter (``-p shaft_speed_hz:=30``, as launch
    YAML writes it) becomes a float; a float with an integral value given for an integer
    parameter becomes an int. Everything else must have the parameter's type, lie in its
    range (open bounds respected) and be one of its ``choices``.

    Raises
    ------
    ParameterError
        Names ``spec.name``, the value and the allowed range or choices.
    """
    kind = _kind(spec)
    bad = ParameterError(spec.name, value, allowed_text(spec))
    if kind is bool:
        if not isinstance(value, bool):
            raise bad
        return value
    if kind is str:
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad
        return value
    if kind in (int, float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad
        lo = -math.inf if spec.lo is None else spec.lo
        hi = math.inf if spec.hi is None else spec.hi
        if kind is int:
            if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
                raise bad
            value = int(value)
            if value < lo or value > hi:
                raise bad
            return value
        try:
            return check_range(spec.name, float(value), lo, hi, lo_open=spec.lo_open,
                               hi_open=spec.hi_open)
        except ParameterError:
            raise bad from None
    return value  # pragma: no cover - specs are bool/int/float/str


def check_changes(specs: Mapping[str, ParamSpec], changes: Mapping[str, object], *,
                  allow_protected: bool) -> dict[str, Any]:
    """Validate a run-time set of parameters; return the coerced values of the known ones.

    Names without a spec (``use_sim_time`` and other parameters rclpy declares) are left
    out. A ``protected`` spec may change only with ``allow_protected``; a ``read_only``
    one never (rclpy refuses those before this is called).

    Raises
    ------
    ParameterError
        The first invalid value, under its ROS parameter name.
    """
    out: dict[str, Any] = {}
    for name, value in changes.items():
        spec = specs.get(name)
        if spec is None:
            continue
        if spec.read_only:
            raise ParameterError(name, value, "set at start-up only (read-only)")
        if spec.protected and not allow_protected:
            raise ParameterError(name, value, PROTECTED_REASON)
        out[name] = check_value(spec, value)
    return out


def renamed(exc: ParameterError, names: Mapping[str, str]) -> ParameterError:
    """``exc`` under the user-facing name ``names[exc.name]`` (itself when not mapped)."""
    if exc.name not in names:
        return exc
    return ParameterError(names[exc.name], exc.value, exc.allowed)


def closest_names(name: str, names: Iterable[str], n: int = 3) -> list[str]:
    """Up to ``n`` of ``names`` closest to ``name``: similar spelling first, then names
    sharing a word (``speed_rpm`` -> ``shaft_speed_rpm``, ``shaft_speed_hz``)."""
    pool = sorted(set(names))
    out = difflib.get_close_matches(name, pool, n=n, cutoff=0.6)
    words = {w for w in name.lower().split("_") if len(w) > 1}
    ranked = sorted((c for c in pool if c not in out),
                    key=lambda c: (-len(words & set(c.lower().split("_"))),
                                   -difflib.SequenceMatcher(None, name, c).ratio()))
    out += [c for c in ranked if words & set(c.lower().split("_"))][:n - len(out)]
    return out


def describe_change(name: str, old: object, new: object) -> str:
    """Log text of one accepted change: ``parameter window_s: 4.0 -> 6.0``."""
    return f"parameter {name}: {old!r} -> {new!r}"


def specs_from_dataclass(cls: type, instance: object | None = None) -> list[ParamSpec]:
    """Specs of the fields of a dataclass whose field metadata has ``unit``/``doc``/``lo``/``hi``
    (and optionally ``lo_open``/``hi_open``).

    Enum fields become string parameters with ``choices``; defaults are taken from
    ``instance`` when given.
    """
    out = []
    for f in dataclasses.fields(cls):
        md = f.metadata
        value = getattr(instance, f.name) if instance is not None else f.default
        choices: tuple[str, ...] = ()
        if isinstance(value, enum.Enum):
            choices = tuple(m.value for m in type(value))
            value = value.value
        out.append(ParamSpec(name=f.name, default=value, description=str(md.get("doc", f.name)),
                             unit=str(md.get("unit", "")), lo=md.get("lo"), hi=md.get("hi"),
                             choices=choices, lo_open=bool(md.get("lo_open", False)),
                             hi_open=bool(md.get("hi_open", False))))
    return out
