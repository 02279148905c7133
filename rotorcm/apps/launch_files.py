"""What the shipped launch files start, as data (no ``launch`` import): one source for
``ros2 launch rotorcm demo.launch.py`` and ``rotorcm launch demo`` (issue 20).

A description is a table of launch arguments (name, default, description, allowed values)
and a function from their values to :class:`rotorcm.launch.NodeSpec` s. The ROS launch files
in ``launch/`` declare the same arguments and turn each spec into a ``launch_ros`` ``Node``
(:func:`node_kwargs`); ``rotorcm launch`` starts the specs as child processes.

``demo``: one machine (simulator + analyzer, optionally the recorder) in ``namespace``, with
the condition ``fault`` of the example bags (``rotorcm bags``) at ``speed_rpm``.
``two_machines``: the same twice, in namespaces ``machine1`` and ``machine2``, each with its
own fault and speed; one recorder records both.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rotorcm.launch import LaunchError, NodeSpec

__all__ = ["DESCRIPTIONS", "Description", "LaunchArgument", "faults", "node_kwargs",
           "parse_launch_arguments"]

PACKAGE = "rotorcm"


@dataclass(frozen=True, slots=True)
class LaunchArgument:
    """One launch argument (``name:=value``); values are text, as in ROS launch."""

    name: str
    default: str
    description: str
    choices: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Description:
    """A launch description: its arguments and the nodes their values start."""

    name: str
    arguments: tuple[LaunchArgument, ...]
    nodes: Callable[[Mapping[str, str]], list[NodeSpec]]

    def specs(self, given: Mapping[str, str] | None = None) -> list[NodeSpec]:
        """Nodes for ``given`` argument values (defaults for the rest).

        Raises
        ------
        LaunchError
            An unknown argument, a value outside its choices, a malformed number or flag.
        """
        return self.nodes(parse_launch_arguments(self, given or {}))


def faults() -> dict[str, dict[str, Any]]:
    """Injectable conditions (the example bags' catalogue): name -> simulator parameters,
    plus ``_sensors`` and ``_fusion`` for the localized-defect example (accelerometer)."""
    from rotorcm.apps.cli.bags import CATALOG

    out: dict[str, dict[str, Any]] = {}
    for e in CATALOG:
        params: dict[str, Any] = dict(e.overrides)
        params["sample_rate_hz"] = float(e.sample_rate_hz)
        if e.accelerometer:
            params["_sensors"] = "displacement,velocity,acceleration"
            params["_fusion"] = "vibration/acceleration"
        out[e.name] = params
    return out


def _flag(name: str, text: str) -> bool:
    low = text.strip().lower()
    if low in ("true", "1", "yes", "on"):
        return True
    if low in ("false", "0", "no", "off", ""):
        return False
    msg = f"launch argument {name}:={text!r} is not a flag (true or false)"
    raise LaunchError(msg)


def _rpm(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0 < value <= 600000):
        msg = f"launch argument {name}:={text!r} must be a shaft speed in (0, 600000] rpm"
        raise LaunchError(msg)
    return value


def _namespace(name: str, text: str) -> str:
    ns = text.strip().strip("/")
    parts = ns.split("/") if ns else []
    if any(not p or not (p[0].isalpha() and p.replace("_", "a").isalnum()) for p in parts):
        msg = (f"launch argument {name}:={text!r} is not a ROS namespace (letters, digits and "
               "'_', each part starting with a letter)")
        raise LaunchError(msg)
    return f"/{ns}" if ns else ""


def parse_launch_arguments(desc: Description, given: Mapping[str, str]) -> dict[str, str]:
    """Every argument of ``desc``: the ``given`` value or its default.

    Raises
    ------
    LaunchError
        An argument ``desc`` does not declare, or a value outside its choices.
    """
    known = {a.name: a for a in desc.arguments}
    unknown = sorted(set(given) - set(known))
    if unknown:
        msg = (f"{desc.name}: unknown launch argument(s) {', '.join(unknown)}; declared: "
               f"{', '.join(known)}")
        raise LaunchError(msg)
    values = {a.name: str(given.get(a.name, a.default)) for a in desc.arguments}
    for a in desc.arguments:
        if a.choices and values[a.name] not in a.choices:
            msg = (f"{desc.name}: launch argument {a.name}:={values[a.name]!r} not one of "
                   f"{', '.join(a.choices)}")
            raise LaunchError(msg)
    return values


def _machine(namespace: str, fault: str, speed_rpm: float, preset: str) -> list[NodeSpec]:
    """Simulator and analyzer of one machine in ``namespace``."""
    params = dict(faults()[fault])
    sensors = params.pop("_sensors", "")
    fusion = params.pop("_fusion", "")
    machine_id = namespace.strip("/").replace("/", "_") or "machine"
    sim = {"preset": preset, "machine_id": machine_id, "shaft_speed_hz": speed_rpm / 60.0,
           **params}
    if sensors:
        sim["sensors"] = sensors
    analyzer: dict[str, Any] = {"bearing": preset, "machine_id": machine_id}
    if fusion:
        analyzer["fusion_topics"] = fusion
    return [NodeSpec("rotor_sim_node", name="rotor_sim_node", namespace=namespace,
                     parameters=sim),
            NodeSpec("fault_analyzer_node", name="fault_analyzer_node", namespace=namespace,
                     parameters=analyzer)]


def _recorder(bag: str) -> NodeSpec:
    """``rotorcm record --all`` into ``bag`` (refuses an existing path, as ``record`` does)."""
    return NodeSpec(f"rotorcm record --all --skip-noise -o {shlex.quote(bag)}",
                    name="rotorcm_recorder")


def _demo(v: Mapping[str, str]) -> list[NodeSpec]:
    specs = _machine(_namespace("namespace", v["namespace"]), v["fault"],
                     _rpm("speed_rpm", v["speed_rpm"]), v["preset"])
    if _flag("record", v["record"]):
        specs.append(_recorder(v["bag"]))
    return specs


def _two(v: Mapping[str, str]) -> list[NodeSpec]:
    specs = [*_machine("/machine1", v["fault1"], _rpm("speed_rpm1", v["speed_rpm1"]),
                       v["preset"]),
             *_machine("/machine2", v["fault2"], _rpm("speed_rpm2", v["speed_rpm2"]),
                       v["preset"])]
    if _flag("record", v["record"]):
        specs.append(_recorder(v["bag"]))
    return specs


def _fault_argument(name: str, default: str) -> LaunchArgument:
    return LaunchArgument(name, default, "injected condition (the example bags' catalogue, "
                          "see bags/README.md)", tuple(faults()))


def _preset_argument() -> LaunchArgument:
    from rotorcm.bearings import available_presets

    return LaunchArgument("preset", "jis6306", "bearing/rotor preset of the simulator and "
                          "the analyzer", tuple(available_presets()))


_RECORD = (LaunchArgument("record", "false", "also record every topic (rotorcm record --all)",
                          ("true", "false")),)


def _bag(default: str) -> LaunchArgument:
    return LaunchArgument("bag", default, "bag written with record:=true (a new path)")


DESCRIPTIONS: dict[str, Description] = {
    "demo": Description("demo", (
        _fault_argument("fault", "inner_waviness"),
        LaunchArgument("speed_rpm", "1500", "shaft speed (rpm)"),
        LaunchArgument("namespace", "", "namespace of the machine's nodes and topics, e.g. "
                       "machine1 (empty = none)"),
        _preset_argument(), *_RECORD, _bag("bags/launch_demo")), _demo),
    "two_machines": Description("two_machines", (
        _fault_argument("fault1", "unbalance"),
        _fault_argument("fault2", "inner_waviness"),
        LaunchArgument("speed_rpm1", "1500", "shaft speed of machine1 (rpm)"),
        LaunchArgument("speed_rpm2", "1800", "shaft speed of machine2 (rpm)"),
        _preset_argument(), *_RECORD, _bag("bags/launch_two_machines")), _two),
}


def node_kwargs(spec: NodeSpec) -> dict[str, Any]:
    """Keyword arguments of ``launch_ros.actions.Node`` for ``spec`` (package ``rotorcm``):
    the first word of the command is the executable (in ``lib/rotorcm``), the rest its
    arguments."""
    argv: Sequence[str] = shlex.split(spec.executable)
    kwargs: dict[str, Any] = {"package": PACKAGE, "executable": argv[0], "output": "screen"}
    if len(argv) > 1:
        kwargs["arguments"] = list(argv[1:])
    if spec.name:
        kwargs["name"] = spec.name
    if spec.namespace:
        kwargs["namespace"] = spec.namespace
    if spec.parameters:
        kwargs["parameters"] = [dict(spec.parameters)]
    if spec.remappings:
        kwargs["remappings"] = list(spec.remappings.items())
    return kwargs
