"""The shipped ROS launch files (launch/*.launch.py) and ``rotorcm launch`` of the same
descriptions.

``launch`` / ``launch_ros`` are not on PyPI, so the launch files are checked in two ways:
their syntax tree (they parse, define ``generate_launch_description``, import only the
launch API and rotorcm.apps.launch_files), and a run of ``generate_launch_description``
against recording doubles of the few launch classes they use (DeclareLaunchArgument,
OpaqueFunction, LaunchConfiguration, Node), whose recorded arguments are compared with
what exists: the executables of the ament package and the parameters the nodes declare.
"""

from __future__ import annotations

import ast
import runpy
import sys
import types
from pathlib import Path

import pytest

from rotorcm.ament import EXECUTABLES
from rotorcm.apps.cli.main import build_parser, main
from rotorcm.apps.launch_files import DESCRIPTIONS, faults, node_kwargs
from rotorcm.launch import LaunchError
from rotorcm.paramspec import check_value
from rotorcm.paths import repo_root

LAUNCH = {p.name.removesuffix(".launch.py"): p
          for p in sorted((repo_root() / "launch").glob("*.launch.py"))}


class _Recorded:
    """A launch class double: keeps its constructor arguments."""

    def __init__(self, *args, **kwargs) -> None:
        self.args, self.kwargs = args, kwargs


class _Config(_Recorded):
    def perform(self, context) -> str:
        return context[self.args[0]]


def _launch_api(monkeypatch) -> None:
    """Recording doubles of the launch API names the launch files import."""
    mods = {name: types.ModuleType(name) for name in
            ("launch", "launch.actions", "launch.substitutions", "launch_ros",
             "launch_ros.actions")}
    mods["launch"].LaunchDescription = lambda entities: list(entities)
    for cls in ("DeclareLaunchArgument", "OpaqueFunction"):
        setattr(mods["launch.actions"], cls, type(cls, (_Recorded,), {}))
    mods["launch.substitutions"].LaunchConfiguration = _Config
    mods["launch_ros.actions"].Node = type("Node", (_Recorded,), {})
    for name, mod in mods.items():
        monkeypatch.setitem(sys.modules, name, mod)


def _run(path: Path, monkeypatch, given: dict[str, str] | None = None):
    """(declared arguments {name: kwargs}, Node kwargs) of one launch file run."""
    _launch_api(monkeypatch)
    entities = runpy.run_path(str(path))["generate_launch_description"]()
    declared = {e.args[0]: e.kwargs for e in entities if type(e).__name__ ==
                "DeclareLaunchArgument"}
    opaque = [e for e in entities if type(e).__name__ == "OpaqueFunction"]
    assert len(opaque) == 1
    context = {name: kw["default_value"] for name, kw in declared.items()} | (given or {})
    nodes = opaque[0].kwargs["function"](context)
    return declared, [n.kwargs for n in nodes]


def _declared_parameters(executable: str, params: dict) -> dict:
    """The node's declared parameter specs by name (the simulator's depend on its model)."""
    if executable == "rotor_sim_node":
        from rotor_sim_node.models import model_param_specs
        from rotor_sim_node.node import NODE_SPECS

        specs = [*NODE_SPECS, *model_param_specs(params.get("model", "ball_bearing"),
                                                 params.get("preset", "jis6306"))]
    else:
        from fault_analyzer_node.node_params import SPECS as specs
    return {s.name: s for s in specs}


def test_there_are_the_two_launch_files():
    assert set(LAUNCH) == {"demo", "two_machines"} == set(DESCRIPTIONS)


@pytest.mark.parametrize("name", sorted(LAUNCH))
def test_launch_file_syntax(name):
    """Parses; defines generate_launch_description(); imports only the launch API and the
    shared description module, by names that exist there; uses its own description."""
    tree = ast.parse(LAUNCH[name].read_text(encoding="utf-8"))
    funcs = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in funcs
    imports = [n for n in tree.body if isinstance(n, ast.ImportFrom)]
    assert {n.module for n in imports} <= {"launch", "launch.actions", "launch.substitutions",
                                          "launch_ros.actions", "rotorcm.apps.launch_files"}
    import rotorcm.apps.launch_files as lf

    own = [a.name for n in imports if n.module == "rotorcm.apps.launch_files" for a in n.names]
    assert own and all(hasattr(lf, a) for a in own)
    keys = [n.slice.value for n in ast.walk(tree) if isinstance(n, ast.Subscript)
            and isinstance(n.value, ast.Name) and n.value.id == "DESCRIPTIONS"]
    assert keys == [name]


@pytest.mark.parametrize("name", sorted(LAUNCH))
def test_declared_arguments_are_the_descriptions(name, monkeypatch):
    """Names, defaults, descriptions and choices as the shared table (rotorcm launch's)."""
    declared, _ = _run(LAUNCH[name], monkeypatch)
    want = DESCRIPTIONS[name].arguments
    assert list(declared) == [a.name for a in want]
    for a in want:
        kw = declared[a.name]
        assert (kw["default_value"], kw["description"]) == (a.default, a.description)
        assert kw["choices"] == (list(a.choices) or None)
        assert kw["choices"] is None or a.default in kw["choices"]


def _cases():
    out = [("demo", {"fault": f}) for f in faults()]
    out += [("demo", {"namespace": "plant/m7", "record": "true", "speed_rpm": "900"}),
            ("two_machines", {}),
            ("two_machines", {"fault1": "outer_spall", "fault2": "clearance",
                              "record": "true"})]
    return out


@pytest.mark.parametrize(("name", "given"), _cases())
def test_nodes_name_only_existing_executables_and_parameters(name, given, monkeypatch):
    """Every Node: package rotorcm, an executable of lib/rotorcm, and parameters the node
    declares, each with a value its spec accepts (type, range, choice); the recorder's
    arguments parse as `rotorcm record`."""
    _, nodes = _run(LAUNCH[name], monkeypatch, given)
    assert nodes
    for kw in nodes:
        assert kw["package"] == "rotorcm" and kw["executable"] in EXECUTABLES
        if kw["executable"] == "rotorcm":
            args = build_parser().parse_args(kw["arguments"])
            assert args.command == "record" and args.all_topics
            assert "parameters" not in kw
            continue
        (params,) = kw["parameters"]
        specs = _declared_parameters(kw["executable"], params)
        unknown = set(params) - set(specs)
        assert not unknown, f"{kw['executable']} declares no {sorted(unknown)}"
        for key, value in params.items():
            check_value(specs[key], value)
    if given.get("record") == "true":
        assert any(kw["executable"] == "rotorcm" for kw in nodes)
    machines = {kw.get("namespace", "") for kw in nodes if kw["executable"] != "rotorcm"}
    assert machines == ({"/machine1", "/machine2"} if name == "two_machines"
                        else {"/" + given["namespace"] if "namespace" in given else ""})


def test_fault_and_speed_reach_the_simulator(monkeypatch):
    _, nodes = _run(LAUNCH["demo"], monkeypatch, {"fault": "unbalance", "speed_rpm": "1800"})
    sim = next(kw for kw in nodes if kw["executable"] == "rotor_sim_node")
    assert sim["parameters"][0]["shaft_speed_hz"] == 30.0
    assert sim["parameters"][0]["eccentricity_m"] == 5e-5


def test_rotorcm_launch_starts_the_same_commands(monkeypatch):
    """`rotorcm launch demo ARGS` builds the argv that launch_ros builds for the same Node:
    executable, its arguments, then --ros-args with name, namespace and parameters."""
    given = {"fault": "ball_waviness", "namespace": "m1", "record": "true"}
    _, nodes = _run(LAUNCH["demo"], monkeypatch, given)
    specs = DESCRIPTIONS["demo"].specs(given)
    assert [node_kwargs(s) for s in specs] == nodes
    for spec, kw in zip(specs, nodes, strict=True):
        argv = spec.argv()
        assert argv[:1 + len(kw.get("arguments", []))] == [kw["executable"],
                                                          *kw.get("arguments", [])]
        assert f"__node:={kw['name']}" in argv
        for key in kw.get("parameters", [{}])[0]:
            assert any(a.startswith(f"{key}:=") for a in argv)


@pytest.mark.parametrize("target", ["demo", "launch/demo.launch.py"])
def test_rotorcm_launch_show_args_lists_the_launch_file_arguments(target, capsys):
    assert main(["launch", target, "--show-args"]) == 0
    out = capsys.readouterr().out
    assert all(f"'{a.name}'" in out for a in DESCRIPTIONS["demo"].arguments)


@pytest.mark.parametrize(("argv", "match"), [
    (["launch", "demo", "fault:=rust"], "fault:='rust' not one of"),
    (["launch", "demo", "speed:=3"], "unknown launch argument"),
    (["launch", "demo", "speed_rpm:=-5"], "must be a shaft speed"),
    (["launch", "demo", "namespace:=9lives"], "not a ROS namespace"),
    (["launch", "demo", "record:=maybe"], "record:='maybe' not one of true, false"),
    (["launch", "demo", "fault"], "not NAME:=VALUE"),
    (["launch", "mine.launch.py"], "use ros2 launch"),
    (["launch", "nodes.yaml", "fault:=unbalance"], "for demo and two_machines only"),
])
def test_rotorcm_launch_rejects_bad_arguments(argv, match, capsys):
    assert main(argv) == 1
    assert match in capsys.readouterr().err


def test_description_errors_are_launch_errors():
    with pytest.raises(LaunchError, match="unknown launch argument"):
        DESCRIPTIONS["two_machines"].specs({"fault": "unbalance"})
