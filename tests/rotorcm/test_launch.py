"""Launch files: parsing, argv construction, and clean stop of child processes."""

from __future__ import annotations

import os
import sys
import textwrap

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.launch import LaunchError, NodeSpec, load_launch_file, parse_launch
from rotorcm.paths import repo_root
from rotorcm.ros.testing import next_domain_id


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


def test_managed_entries_start_with_the_flag_and_have_their_node_names():
    """managed: true puts --managed before the ROS arguments; the fully qualified name is
    the one the lifecycle client addresses; a non-boolean managed is refused."""
    (sim, ana, mod) = parse_launch({"nodes": [
        {"executable": "rotor_sim_node", "namespace": "/m1", "managed": True},
        {"executable": "fault_analyzer_node", "name": "ana", "managed": False},
        {"executable": "python -m fault_analyzer_node.node"}]})
    assert sim.argv() == ["rotor_sim_node", "--managed", "--ros-args", "-r", "__ns:=/m1"]
    assert sim.fully_qualified_name == "/m1/rotor_sim_node"
    assert ana.argv()[:2] == ["fault_analyzer_node", "--ros-args"]
    assert ana.fully_qualified_name == "/ana" and mod.fully_qualified_name == "/fault_analyzer_node"
    with pytest.raises(LaunchError, match="'managed' must be true or false"):
        parse_launch({"nodes": [{"executable": "a", "managed": "yes"}]})


def test_launch_brings_managed_nodes_up_in_order(tmp_path, capsys, monkeypatch):
    """rotorcm launch --managed: both console scripts start with --managed and are
    configured and activated in file order through their lifecycle services."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(repo_root()),
                                                      os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv("ROS_DOMAIN_ID", str(next_domain_id()))
    f = tmp_path / "managed.yaml"
    f.write_text(f"nodes:\n"
                 f"  - executable: {sys.executable} -m rotor_sim_node.node\n"
                 f"    parameters: {{sample_rate_hz: 2000.0, chunk_samples: 200}}\n"
                 f"  - executable: {sys.executable} -m fault_analyzer_node.node\n")
    assert main(["launch", str(f), "--managed", "--duration-s", "2"]) == 0
    out = capsys.readouterr().out
    assert "rotor_sim_node.node --managed --ros-args" in out
    up = [line for line in out.splitlines() if line.startswith("[launch] /")]
    assert up == ["[launch] /rotor_sim_node: active", "[launch] /fault_analyzer_node: active"]
    assert "stopped 2 node(s), exit codes [0, 0]" in out
