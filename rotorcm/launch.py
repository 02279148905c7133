"""Launch files without ROS launch (not on PyPI): a YAML list of nodes -> child processes.

File format::

    nodes:
      - executable: rotor_sim_node          # console script (or "python -m module")
        name: sim                            # optional node name remap (__node)
        namespace: /machine1                 # optional namespace (__ns)
        parameters: {shaft_speed_hz: 25.0, machine_id: m1}
        remappings: {vibration/displacement: vib}   # optional topic remaps
      - executable: fault_analyzer_node
        namespace: /machine1
        managed: true                        # optional: the lifecycle node (--managed)
        parameters: {bearing: jis6306}

Each node becomes one child process started as
``<executable> [--managed] --ros-args -r __node:=NAME -r __ns:=NS -p key:=value -r from:=to``.
``rotorcm launch`` configures and activates the managed nodes in the order of the file.
"""

from __future__ import annotations

import json
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rotorcm.errors import RotorcmError

__all__ = ["LaunchError", "NodeSpec", "load_launch_file", "parse_launch"]


class LaunchError(RotorcmError):
    """A launch file is missing or malformed; the message names the entry and field."""


@dataclass(frozen=True, slots=True)
class NodeSpec:
    """One node to start: executable, optional name/namespace, parameters, remappings."""

    executable: str
    name: str = ""
    namespace: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)
    remappings: dict[str, str] = field(default_factory=dict)
    managed: bool = False

    def argv(self) -> list[str]:
        """Command line of the child process."""
        cmd = shlex.split(self.executable) + (["--managed"] if self.managed else [])
        ros = ["--ros-args"]
        if self.name:
            ros += ["-r", f"__node:={self.name}"]
        if self.namespace:
            ros += ["-r", f"__ns:={self.namespace}"]
        for key, value in self.parameters.items():
            ros += ["-p", f"{key}:={_param_text(value)}"]
        for src, dst in self.remappings.items():
            ros += ["-r", f"{src}:={dst}"]
        return cmd + (ros if len(ros) > 1 else [])

    @property
    def label(self) -> str:
        """Short display name, e.g. ``/machine1/sim``."""
        base = self.name or shlex.split(self.executable)[-1]
        return f"{self.namespace.rstrip('/')}/{base}" if self.namespace else base

    @property
    def fully_qualified_name(self) -> str:
        """``/NS/NAME`` of the node: ``name``, else the node's default name, which for
        the console scripts is the executable's (``python -m pkg.node`` gives ``pkg``)."""
        base = self.name or shlex.split(self.executable)[-1].split("/")[-1].split(".")[0]
        return f"{self.namespace.rstrip('/')}/{base}" if self.namespace else f"/{base}"


def _param_text(value: Any) -> str:
    """YAML-compatible text of a parameter value, as ``-p key:=value`` expects."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    if isinstance(value, float):
        return repr(value)
    return json.dumps(value)


_ALLOWED = {"executable", "managed", "name", "namespace", "parameters", "remappings"}


def parse_launch(data: Any, source: str = "<launch>") -> list[NodeSpec]:
    """Node specs from parsed YAML.

    Raises
    ------
    LaunchError
        No ``nodes`` list, an entry that is not a mapping, an unknown field, a missing
        executable, parameters/remappings that are not mappings, or ``managed`` that is
        not a boolean.
    """
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list) or not data["nodes"]:
        msg = f"{source}: expected a top-level 'nodes:' list with at least one entry"
        raise LaunchError(msg)
    specs = []
    for i, entry in enumerate(data["nodes"]):
        where = f"{source}: nodes[{i}]"
        if not isinstance(entry, dict):
            msg = f"{where} must be a mapping, got {type(entry).__name__}"
            raise LaunchError(msg)
        unknown = set(entry) - _ALLOWED
        if unknown:
            msg = f"{where}: unknown field(s) {', '.join(sorted(unknown))}; allowed: " \
                  f"{', '.join(sorted(_ALLOWED))}"
            raise LaunchError(msg)
        if not isinstance(entry.get("executable"), str) or not entry["executable"].strip():
            msg = f"{where}: 'executable' (a console script name) is required"
            raise LaunchError(msg)
        for key in ("parameters", "remappings"):
            if not isinstance(entry.get(key, {}), dict):
                msg = f"{where}: '{key}' must be a mapping"
                raise LaunchError(msg)
        if not isinstance(entry.get("managed", False), bool):
            msg = f"{where}: 'managed' must be true or false"
            raise LaunchError(msg)
        specs.append(NodeSpec(executable=entry["executable"], name=str(entry.get("name", "")),
                              managed=entry.get("managed", False),
                              namespace=str(entry.get("namespace", "")),
                              parameters=dict(entry.get("parameters", {})),
                              remappings={str(k): str(v)
                                          for k, v in entry.get("remappings", {}).items()}))
    return specs


def load_launch_file(path: str | Path) -> list[NodeSpec]:
    """Read and parse a launch YAML file (raises LaunchError with a one-line reason).

    Raises
    ------
    LaunchError
        The file does not exist or is not valid YAML.
    """
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text("utf-8"))
    except FileNotFoundError:
        msg = f"launch file {p} not found"
        raise LaunchError(msg) from None
    except yaml.YAMLError as exc:
        msg = f"{p}: not valid YAML ({str(exc).splitlines()[0]})"
        raise LaunchError(msg) from None
    return parse_launch(data, str(p))
