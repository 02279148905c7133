"""Launch files: parsing, argv construction, and clean stop of child processes."""

from __future__ import annotations

import sys
import textwrap

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.launch import LaunchError, NodeSpec, load_launch_file, parse_launch


def test_argv_has_ros_args_for_name_namespace_params_remaps():
    """Parameters become -p key:=value with YAML-typed text; remaps -r from:=to."""
    spec = NodeSpec(executable="rotor_sim_node", name="sim", namespace="/m1",
                    parameters={"speed_rpm": 1500.0, "publish_clock": False, "machine_id": "m1",
                                "chunk": 200},
                    remappings={"vibration/displacement": "vib"})
    assert spec.argv() == ["rotor_sim_node", "--ros-args", "-r", "__node:=sim", "-r",
                           "__ns:=/m1", "-p", "speed_rpm:=1500.0", "-p", "publish_clock:=false",
                           "-p", "machine_id:=m1", "-p", "chunk:=200", "-r",
                           "vibration/displacement:=vib"]
    assert spec.label == "/m1/sim"


@pytest.mark.parametrize(("data", "match"), [
    ({}, "nodes"),
    ({"nodes": []}, "nodes"),
    ({"nodes": ["x"]}, r"nodes\[0\] must be a mapping"),
    ({"nodes": [{"name": "a"}]}, "'executable'"),
    ({"nodes": [{"executable": "a", "param": {}}]}, "unknown field"),
    ({"nodes": [{"executable": "a", "parameters": [1]}]}, "'parameters' must be a mapping"),
])
def test_malformed_launch_rejected(data, match):
    """Each malformed shape gives a LaunchError naming the entry and field."""
    with pytest.raises(LaunchError, match=match):
        parse_launch(data)


def test_missing_and_invalid_yaml(tmp_path):
    """Missing file and invalid YAML are one-line errors."""
    with pytest.raises(LaunchError, match="not found"):
        load_launch_file(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes: [\n")
    with pytest.raises(LaunchError, match="not valid YAML"):
        load_launch_file(bad)


def test_launch_starts_and_stops_children(tmp_path, capsys):
    """Two child processes start, their output is prefixed, and --duration-s stops them."""
    script = tmp_path / "child.py"
    script.write_text(textwrap.dedent("""
        import signal, sys, time
        print("child up", flush=True)
        def stop(*_):
            print("child got SIGINT", flush=True)
            sys.exit(0)
        signal.signal(signal.SIGINT, stop)
        while True:
            time.sleep(0.05)
    """))
    f = tmp_path / "l.yaml"
    f.write_text(f"nodes:\n  - executable: {sys.executable} {script}\n    name: a\n"
                 f"  - executable: {sys.executable} {script}\n    name: b\n")
    assert main(["launch", str(f), "--duration-s", "2"]) == 0
    out = capsys.readouterr().out
    assert "[a] child up" in out and "[b] child up" in out
    assert out.count("child got SIGINT") == 2
    assert "stopped 2 node(s), exit codes [0, 0]" in out


def test_help_example_names_only_declared_parameters():
    """The example in ``rotorcm launch --help`` uses parameters the nodes declare (it named
    speed_rpm, which rotor_sim_node silently ignored)."""
    import yaml

    import rotorcm.launch
    from fault_analyzer_node.node_params import SPECS
    from rotor_sim_node.models import model_param_specs
    from rotor_sim_node.node import NODE_SPECS

    doc = rotorcm.launch.__doc__
    block = doc.split("File format::", 1)[1].split("\n\n")[1]
    declared = {"rotor_sim_node": {s.name for s in [*NODE_SPECS, *model_param_specs()]},
                "fault_analyzer_node": {s.name for s in SPECS}}
    specs = parse_launch(yaml.safe_load(textwrap.dedent(block)))
    assert [s.executable for s in specs] == ["rotor_sim_node", "fault_analyzer_node"]
    for spec in specs:
        assert set(spec.parameters) <= declared[spec.executable], spec.parameters
