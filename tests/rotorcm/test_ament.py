"""The suite as the ament package ``rotorcm``: the files colcon installs (setup.py data_files,
setup.cfg script dirs), the prefix that ``make env`` fills (rotorcm/ament.py), and the real
install location of this environment, resolved with ament_index_python as ``ros2 run`` /
``ros2 pkg executables`` / ``ros2 launch`` resolve them."""

from __future__ import annotations

import configparser
import os
import runpy
import sys
from pathlib import Path

import pytest
from ament_index_python.packages import (
    get_package_prefix,
    get_package_share_directory,
    get_packages_with_prefixes,
)
from ament_index_python.resources import get_resource

from rotorcm.ament import EXECUTABLES, PACKAGE, data_files, install_prefix
from rotorcm.paths import repo_root

ROOT = repo_root()


def _executables(prefix: Path) -> set[str]:
    """What ``ros2 pkg executables rotorcm`` lists: executable files in lib/rotorcm."""
    lib = prefix / "lib" / PACKAGE
    return {p.name for p in lib.iterdir() if p.is_file() and os.access(p, os.X_OK)}


def _setup_py_arguments() -> dict:
    """The keyword arguments setup.py passes to setup(), captured as colcon does."""
    import setuptools

    captured: dict = {}
    real = setuptools.setup
    setuptools.setup = lambda **kw: captured.update(kw)
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        runpy.run_path(str(ROOT / "setup.py"))
    finally:
        setuptools.setup = real
        os.chdir(cwd)
    return captured


def test_setup_py_installs_marker_manifest_launch_and_layout():
    """The two entries colcon-ros checks (marker in the resource index, package.xml in
    share/rotorcm), the launch files and the layout; every source exists."""
    mapping = {f"{dest}/{Path(src).name}": src
               for dest, srcs in _setup_py_arguments()["data_files"] for src in srcs}
    assert mapping[f"share/ament_index/resource_index/packages/{PACKAGE}"] == "resource/rotorcm"
    assert mapping[f"share/{PACKAGE}/package.xml"] == "package.xml"
    assert {"share/rotorcm/launch/demo.launch.py", "share/rotorcm/launch/two_machines.launch.py",
            "share/rotorcm/foxglove/rotorcm_layout.json"} <= set(mapping)
    assert all((ROOT / src).is_file() for src in mapping.values())
    assert (ROOT / "resource" / PACKAGE).read_bytes() == b""


def test_setup_cfg_puts_scripts_in_lib_rotorcm():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["develop"]["script_dir"] == "$base/lib/rotorcm"
    assert cfg["install"]["install_scripts"] == "$base/lib/rotorcm"


def test_package_xml_is_an_ament_python_package_of_the_console_scripts():
    """catkin_pkg (as colcon and rosdep read it): name, build type, run dependencies; the
    executables are the pyproject console scripts."""
    import tomllib

    from catkin_pkg.package import parse_package

    pkg = parse_package(str(ROOT / "package.xml"))
    assert pkg.name == PACKAGE
    assert pkg.get_build_type() == "ament_python"
    deps = {d.name for d in pkg.exec_depends}
    assert {"rclpy", "rotorcm_msgs", "diagnostic_msgs", "launch_ros"} <= deps
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert set(EXECUTABLES) == set(scripts)


def test_install_prefix_resolves_with_ament_index(tmp_path, monkeypatch):
    """A prefix filled by rotorcm.ament: the package, its share directory, its resource and
    its executables resolve as ROS tools resolve them; a second run replaces its own files."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name in EXECUTABLES:
        (bin_dir / name).write_text("#!/bin/sh\necho ok\n")
        (bin_dir / name).chmod(0o755)
    prefix = tmp_path / "prefix"
    install_prefix(prefix, bin_dir=bin_dir)
    install_prefix(prefix, bin_dir=bin_dir)  # idempotent
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert get_packages_with_prefixes() == {PACKAGE: str(prefix)}
    assert get_package_prefix(PACKAGE) == str(prefix)
    share = Path(get_package_share_directory(PACKAGE))
    assert share == prefix / "share" / PACKAGE
    assert (share / "package.xml").read_bytes() == (ROOT / "package.xml").read_bytes()
    assert (share / "launch" / "demo.launch.py").is_file()
    assert get_resource("packages", PACKAGE) == ("", str(prefix))
    assert _executables(prefix) == set(EXECUTABLES)
    for name in EXECUTABLES:
        assert (prefix / "lib" / PACKAGE / name).resolve() == (bin_dir / name).resolve()


def test_install_prefix_without_console_scripts_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"console script .*rotorcm not found"):
        install_prefix(tmp_path / "p", bin_dir=tmp_path / "nobin")


def test_installed_in_this_environment(monkeypatch):
    """The real install location: ``make env`` wrote the ament files into this venv's prefix
    (the ROS wheels' bootstrapper does not set AMENT_PREFIX_PATH: the prefix is sys.prefix),
    so ``ros2 run rotorcm rotor_sim_node`` finds the venv's console script."""
    prefix = Path(sys.prefix)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert get_package_prefix(PACKAGE) == str(prefix), (
        "the rotorcm ament package is not installed in this environment: run `make env`")
    share = Path(get_package_share_directory(PACKAGE))
    assert (share / "package.xml").read_bytes() == (ROOT / "package.xml").read_bytes()
    assert {p.name for p in (share / "launch").glob("*.launch.py")} == {
        p.name for p in (ROOT / "launch").glob("*.launch.py")}
    assert _executables(prefix) >= set(EXECUTABLES)
    for name in EXECUTABLES:
        assert (prefix / "lib" / PACKAGE / name).resolve() == (prefix / "bin" / name).resolve()


def test_data_files_lists_every_launch_file():
    launch = dict(data_files())["share/rotorcm/launch"]
    assert launch == sorted(f"launch/{p.name}" for p in (ROOT / "launch").glob("*.launch.py"))
