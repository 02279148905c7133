"""Declare ROS parameters with descriptors (description with unit, range) from specs.

One path for both nodes:

- :func:`declare_all` checks every start-up override against its spec before declaring it
  (an int for a double is coerced; a bad value raises :class:`ParameterError` naming the
  parameter, the value and the range, which ``run_node`` prints as one ``ERROR:`` line);
- :func:`warn_undeclared` warns about overrides no declaration used (typos, ``speed_rpm``);
- :class:`RuntimeParams` validates a run-time set (type, range, choices, protected
  parameters) under the ROS names, then logs every accepted change with old and new value.

Cross-parameter validation stays in the core dataclasses: a node's ``on_set_parameters``
callback builds the new core parameter set and rejects the change with the core error text.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.node import Node

from rotorcm.paramspec import (
    ParamSpec,
    allowed_text,
    check_changes,
    check_value,
    closest_names,
    describe_change,
)

__all__ = ["ParamSpec", "RuntimeParams", "declare_all", "descriptor", "warn_undeclared"]

_INT_MIN, _INT_MAX = -(2**63), 2**63 - 1
_FLOAT_MAX = sys.float_info.max


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """ParameterDescriptor with the unit in the description and the spec's range.

    Every numeric parameter gets a range (a missing bound is the type's limit); an open
    bound is shown closed in the descriptor (ROS ranges are closed) and enforced by the
    node's set callback. ``additional_constraints`` states the exact allowed values.
    """
    unit = f" ({spec.unit})" if spec.unit and spec.unit != "-" else ""
    desc = ParameterDescriptor(description=f"{spec.description}{unit}", read_only=spec.read_only)
    default = spec.default
    lo, hi = spec.lo, spec.hi
    if isinstance(default, bool):
        pass
    elif isinstance(default, int):
        desc.type = ParameterType.PARAMETER_INTEGER
        desc.integer_range = [IntegerRange(from_value=_INT_MIN if lo is None else int(lo),
                                           to_value=_INT_MAX if hi is None else int(hi), step=1)]
    elif isinstance(default, float):
        desc.type = ParameterType.PARAMETER_DOUBLE
        desc.floating_point_range = [FloatingPointRange(
            from_value=max(-_FLOAT_MAX, -_FLOAT_MAX if lo is None else float(lo)),
            to_value=min(_FLOAT_MAX, _FLOAT_MAX if hi is None else float(hi)), step=0.0)]
    notes = []
    if spec.choices or (not isinstance(default, bool | str)):
        notes.append(("one of " + ", ".join(spec.choices)) if spec.choices
                     else f"allowed {allowed_text(spec)}")
    if spec.protected:
        notes.append("read-only at run time unless allow_runtime_reconfigure:=true")
    desc.additional_constraints = "; ".join(notes)
    return desc


def declare_all(node: Node, specs: Iterable[ParamSpec]) -> dict[str, Any]:
    """Declare every spec on ``node``; returns the effective values (overrides applied).

    A start-up override (``-p name:=value``, ``parameter_overrides``) is checked with
    :func:`~rotorcm.paramspec.check_value` first, so ``-p shaft_speed_hz:=30`` is declared
    as 30.0.

    Raises
    ------
    ParameterError
        An override of the wrong type or out of range (parameter, value and range named).
    """
    overrides = node._parameter_overrides  # rclpy: -p, params files and the constructor's
    out: dict[str, Any] = {}
    for spec in specs:
        value = spec.default
        if spec.name in overrides:
            value = check_value(spec, overrides[spec.name].value)
        param = node.declare_parameter(spec.name, value, descriptor(spec), ignore_override=True)
        out[spec.name] = param.value
    return out


def undeclared_overrides(node: Node) -> dict[str, list[str]]:
    """Start-up overrides that no declaration of ``node`` used -> the closest declared names.

    rclpy keeps such overrides silently (``qos_overrides.*`` are left out: rclpy declares
    them on demand)."""
    names = [n for n in node._parameter_overrides
             if not node.has_parameter(n) and not n.startswith("qos_overrides.")]
    declared = list(node.get_parameters_by_prefix(""))
    return {n: closest_names(n, declared) for n in names}


def warn_undeclared(node: Node) -> dict[str, list[str]]:
    """Warn once per unknown start-up override, naming the closest declared parameters."""
    unknown = undeclared_overrides(node)
    for name, close in unknown.items():
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        node.get_logger().warning(f"unknown parameter {name!r} ignored (not declared by "
                                  f"{node.get_name()}){hint}")
    return unknown


class RuntimeParams:
    """Run-time parameter sets of one node: validation under the ROS names, change log.

    Parameters
    ----------
    node : Node
        The node (for its logger).
    specs : iterable of ParamSpec
        The node's declared specs.
    allow_protected : bool
        Whether ``protected`` specs may change at run time (``allow_runtime_reconfigure``).
    """

    def __init__(self, node: Node, specs: Iterable[ParamSpec], *,
                 allow_protected: bool = False) -> None:
        self._node = node
        self.specs = {s.name: s for s in specs}
        self.allow_protected = bool(allow_protected)

    def check(self, params: Iterable[Any]) -> dict[str, Any]:
        """Coerced values of a set (``rclpy.Parameter`` list) for this node's specs.

        Raises
        ------
        ParameterError
            First invalid value or protected parameter (the reason says how to allow it).
        """
        return check_changes(self.specs, {p.name: p.value for p in params},
                             allow_protected=self.allow_protected)

    def log_accepted(self, old: dict[str, Any], changes: dict[str, Any]) -> list[str]:
        """Log each accepted change whose value differs, ``parameter NAME: OLD -> NEW``."""
        lines = [describe_change(k, old.get(k), v) for k, v in changes.items()
                 if old.get(k) != v]
        for line in lines:
            self._node.get_logger().info(line)
        return lines
