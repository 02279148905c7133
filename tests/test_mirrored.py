"""Every module ``pkg/x.py`` has its test file ``tests/pkg/test_x.py`` (docs/TEAM.md, issue 18).

Mirrored path: ``rotorcm/bag/reader.py`` -> ``tests/rotorcm/bag/test_reader.py``,
``rotorcm/apps/cli/_output.py`` -> ``tests/rotorcm/apps/cli/test__output.py``. Packages'
``__init__.py`` and ``__main__.py`` are not modules of their own here.

A module without its mirrored file must be listed below, with the reason:

* :data:`NO_LOGIC`: constants, or ROS plumbing that only wires rclpy objects;
* :data:`TESTED_ELSEWHERE`: logic whose behaviour a test file of another name drives (the CLI
  subcommands through ``rotorcm.apps.cli.main``, the nodes in in-process graphs); the entry
  names that file and a text it must contain (the module or the subcommand).

The lists may only shrink: an entry whose module gained its mirrored test, or disappeared,
fails the test until it is removed, and :data:`MAX_UNMIRRORED` caps their length (lower it
when you remove entries).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rotorcm", "rotor_sim_node", "fault_analyzer_node")

#: module -> why it has no behaviour of its own to test
NO_LOGIC: dict[str, str] = {
    "rotorcm/config.py": "two constants read from the environment (FASTMATH, NUMBA_CACHE)",
    "rotorcm/bag/keys.py": "string constants: the bag custom_data keys",
    "rotorcm/ros/qos.py": "rclpy QoSProfile constants",
    "rotorcm/ros/main.py": "console-script entry: rclpy init, spin, shutdown of one node",
    "rotorcm/ros/testing.py": "helpers of the in-process ROS tests (every ROS test uses them)",
}

#: module -> (test file that drives it, text that file contains)
TESTED_ELSEWHERE: dict[str, tuple[str, str]] = {
    "rotorcm/apps/cli/analyze.py": ("tests/rotorcm/importers/test_cli_import_analyze.py",
                                    '"analyze"'),
    "rotorcm/apps/cli/bags.py": ("tests/rotorcm/apps/cli/test__output.py", '"bags"'),
    "rotorcm/apps/cli/identify.py": ("tests/fault_analyzer_node/test_identification_bag.py",
                                     '"identify"'),
    "rotorcm/apps/cli/import_.py": ("tests/rotorcm/importers/test_cli_import_analyze.py",
                                    '"import"'),
    "rotorcm/apps/cli/info.py": ("tests/rotorcm/test_bag_cli.py", '"info"'),
    "rotorcm/apps/cli/launch.py": ("tests/rotorcm/test_launch.py", '"launch"'),
    "rotorcm/apps/cli/play.py": ("tests/rotorcm/test_bag_cli.py", '"play"'),
    "rotorcm/apps/cli/repair.py": ("tests/rotorcm/test_bag_cli.py", '"repair"'),
    "rotorcm/apps/cli/simulate.py": ("tests/rotor_sim_node/test_recording.py", '"simulate"'),
    "rotorcm/apps/cli/sweep.py": ("tests/rotorcm/apps/test_sweep.py", '"sweep"'),
    "rotorcm/apps/crashcheck.py": ("tests/rotorcm/apps/cli/test_record.py",
                                   "rotorcm.apps.crashcheck"),
    "rotorcm/bag/_mcapfile.py": ("tests/rotorcm/bag/test_reader.py", "BagReader"),
    "rotorcm/ros/bagtools.py": ("tests/rotorcm/ros/test_recorder.py", "rotorcm.ros.bagtools"),
    "rotorcm/apps/report/trendfig.py": ("tests/rotorcm/apps/report/test_trendpage.py",
                                        "trend.png"),
    "rotorcm/apps/view/bag_source.py": ("tests/rotorcm/apps/view/test_bridge.py", "BagSource("),
    "rotorcm/apps/view/ros_source.py": ("tests/rotorcm/apps/view/test_bridge.py", "GraphSource"),
    "rotor_sim_node/node.py": ("tests/rotor_sim_node/test_sim_node.py", "rotor_sim_node.node"),
    "fault_analyzer_node/node.py": ("tests/fault_analyzer_node/test_analyzer_node.py",
                                    "fault_analyzer_node.node"),
    "fault_analyzer_node/node_params.py": ("tests/fault_analyzer_node/test_analyzer_node.py",
                                           "node_params"),
}

#: ceiling of the two lists together (today's length; lower it, never raise it)
MAX_UNMIRRORED = 24


def mirrored_test(module: Path) -> Path:
    """``tests/<pkg path>/test_<module>.py`` of a module path relative to the repository."""
    return Path("tests") / module.parent / f"test_{module.name}"


def modules() -> list[Path]:
    """Every module of the three packages, relative to the repository."""
    return [p.relative_to(ROOT) for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))
            if p.name not in ("__init__.py", "__main__.py")]


def unmirrored() -> set[str]:
    """Modules without their mirrored test file."""
    return {m.as_posix() for m in modules() if not (ROOT / mirrored_test(m)).is_file()}


def test_mirrored_path_rule():
    assert mirrored_test(Path("rotorcm/bag/reader.py")) == Path("tests/rotorcm/bag/test_reader.py")
    assert mirrored_test(Path("rotorcm/apps/cli/_output.py")) == Path(
        "tests/rotorcm/apps/cli/test__output.py")


def test_every_module_has_its_test_or_a_listed_reason():
    missing = unmirrored() - set(NO_LOGIC) - set(TESTED_ELSEWHERE)
    assert not missing, ("modules without tests/<pkg>/test_<module>.py (write one, or list the "
                         "module with its reason in tests/test_mirrored.py):\n  "
                         + "\n  ".join(sorted(missing)))


def test_the_lists_only_hold_modules_that_still_need_them():
    listed = set(NO_LOGIC) | set(TESTED_ELSEWHERE)
    assert not set(NO_LOGIC) & set(TESTED_ELSEWHERE)
    stale = listed - unmirrored()
    assert not stale, ("listed in tests/test_mirrored.py but mirrored now or gone; remove "
                       "and lower MAX_UNMIRRORED:\n  " + "\n  ".join(sorted(stale)))
    assert len(listed) <= MAX_UNMIRRORED, "the exemption lists may shrink, not grow"


def test_tested_elsewhere_names_a_test_that_drives_the_module():
    for module, (test_file, text) in TESTED_ELSEWHERE.items():
        path = ROOT / test_file
        assert path.is_file(), f"{module}: {test_file} does not exist"
        assert text in path.read_text(encoding="utf-8"), f"{module}: {test_file} lacks {text!r}"


def test_most_modules_are_mirrored():
    n = len(modules())
    assert n > 100 and len(unmirrored()) <= MAX_UNMIRRORED < n // 3
