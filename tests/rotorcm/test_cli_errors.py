"""CLI rule (issue 17): a user error is one ``ERROR:`` line and exit 1, never a traceback;
a failed command removes what it created and nothing else."""

from __future__ import annotations

import os
import sys
import textwrap

import numpy as np
import pytest
from scipy.io import savemat

from rotorcm.apps.cli.main import main
from rotorcm.bag.synthetic import write_synthetic_bag


def _one_error(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("ERROR:")]
    assert len(errors) == 1 and "Traceback" not in err, err
    assert all(n in errors[0] for n in needles), errors[0]
    return errors[0]


# ------------------------------------------------------------------ bag not found (one helper)
@pytest.mark.parametrize("argv", [["info"], ["play"], ["repair"], ["identify"],
                                  ["report", "-o", "OUT"], ["analyze"]])
def test_missing_bag_is_the_same_one_line_error_everywhere(argv, tmp_path, capsys):
    missing = tmp_path / "nope"
    args = [a.replace("OUT", str(tmp_path / "out")) for a in argv]
    assert main([args[0], str(missing), *args[1:]]) == 1
    assert _one_error(capsys) == f"ERROR: bag not found: {missing}"


def test_pending_stub_module_is_gone():
    import importlib.util

    assert importlib.util.find_spec("rotorcm.apps.cli._pending") is None


# ------------------------------------------------------------------------------ import .mat
@pytest.mark.parametrize(("variables", "needle"), [
    ({"X105_DE_time": "not numbers", "X105RPM": np.array([[1797]])}, "a string"),
    ({"X105_DE_time": np.array([np.ones(3), "x"], dtype=object), "X105RPM": np.array([[1797]])},
     "a cell array"),
    ({"X105_DE_time": np.ones((50, 1)), "X105RPM": "1797"}, "X105RPM holds a string"),
    ({"X105_DE_time": np.ones((50, 1)), "X105RPM": np.array([np.ones(1), "x"], dtype=object)},
     "X105RPM holds a cell array"),
    ({"X105_DE_time": np.ones((50, 1)) * (1 + 2j), "X105RPM": np.array([[1797]])},
     "complex numbers"),
    ({"X105_DE_time": np.ones((50, 2)), "X105RPM": np.array([[1797]])}, "not a matrix"),
    ({"X105_DE_time": np.ones((50, 1)), "X105RPM": np.zeros((0, 0))}, "one finite shaft speed"),
])
def test_import_of_non_numeric_or_complex_mat_is_one_error_and_no_bag(variables, needle,
                                                                        tmp_path, capsys):
    """Strings, cell arrays, complex values, a matrix, an empty RPM: ERROR, no bag written."""
    mat = tmp_path / "12k_Drive_End_IR007_0_105.mat"
    savemat(mat, variables)
    out = tmp_path / "bag"
    assert main(["import", str(mat), "--out", str(out)]) == 1
    _one_error(capsys, needle)
    assert not out.exists()


def test_import_write_failure_removes_the_partial_bag(tmp_path, capsys, monkeypatch):
    """A failure while the bag is written leaves no bag behind (the retry can run)."""
    import rotorcm.importers.bag as importer
    from rotorcm.errors import BagError

    mat = tmp_path / "12k_Drive_End_IR007_0_105.mat"
    savemat(mat, {"X105_DE_time": np.ones((1200, 1)), "X105RPM": np.array([[1797]])})
    real = importer.encode_block

    def fail_late(block):
        if block.first_sample_index > 0:
            raise BagError("disk gave up")
        return real(block)

    monkeypatch.setattr(importer, "encode_block", fail_late)
    out = tmp_path / "bag"
    assert main(["import", str(mat), "--out", str(out), "--block-s", "0.01"]) == 1
    _one_error(capsys, "disk gave up")
    assert not out.exists()
    monkeypatch.setattr(importer, "encode_block", real)
    assert main(["import", str(mat), "--out", str(out), "--block-s", "0.01"]) == 0


# ------------------------------------------------------------------------------- report -o
@pytest.fixture
def small_bag(tmp_path):
    return write_synthetic_bag(tmp_path / "bag", 4) and tmp_path / "bag"


def test_report_into_a_path_under_a_file_is_one_error(small_bag, tmp_path, capsys):
    """-o FILE/sub (NotADirectoryError before): ERROR naming the file, nothing created."""
    afile = tmp_path / "notes.txt"
    afile.write_text("mine")
    assert main(["report", str(small_bag), "-o", str(afile / "sub")]) == 1
    _one_error(capsys, "is a file, not a directory", str(afile))
    assert afile.read_text() == "mine"


def test_report_into_an_unwritable_path_is_one_error(small_bag, capsys):
    """An unwritable place (PermissionError before). /sys refuses new entries even to root
    (EPERM), where permission bits would not stop root."""
    target = "/sys/rotorcm-report-test/out"
    if not os.path.isdir("/sys") or _can_mkdir("/sys"):
        pytest.skip("/sys is writable here")
    assert main(["report", str(small_bag), "-o", target]) == 1
    _one_error(capsys, "cannot write report directory", target)


def _can_mkdir(parent: str) -> bool:
    probe = os.path.join(parent, f"rotorcm-probe-{os.getpid()}")
    try:
        os.mkdir(probe)
    except OSError:
        return False
    os.rmdir(probe)
    return True


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores permission bits")
def test_report_into_a_read_only_directory_is_one_error(small_bag, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    assert main(["report", str(small_bag), "-o", str(ro / "out")]) == 1
    _one_error(capsys, "cannot write report directory")


def test_failed_report_removes_the_directory_it_created(tmp_path, capsys):
    """A corrupt bag: ERROR, and the new output directory is gone again; an existing one
    keeps its files."""
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "bad_0.mcap").write_bytes(bytes(range(256)) * 4)
    out = tmp_path / "new" / "report"
    assert main(["report", str(bad), "-o", str(out)]) == 1
    _one_error(capsys)
    assert not (tmp_path / "new").exists()
    keep = tmp_path / "existing"
    keep.mkdir()
    (keep / "mine.txt").write_text("x")
    assert main(["report", str(bad), "-o", str(keep)]) == 1
    _one_error(capsys)
    assert [p.name for p in keep.iterdir()] == ["mine.txt"]


# ---------------------------------------------------------------------------------- launch
@pytest.mark.parametrize("kind", ["missing", "not_executable"])
def test_launch_of_a_command_that_cannot_start_is_one_error(kind, tmp_path, capsys):
    """FileNotFoundError / PermissionError from the second node: ERROR naming it; the first
    node, already started, is stopped."""
    child = tmp_path / "child.py"
    child.write_text(textwrap.dedent("""
        import signal, sys, time
        print("child up", flush=True)
        signal.signal(signal.SIGINT, lambda *_: sys.exit(0))
        while True:
            time.sleep(0.05)
    """))
    if kind == "missing":
        cmd = str(tmp_path / "no_such_node")
    else:
        cmd = str(tmp_path / "plain.txt")
        (tmp_path / "plain.txt").write_text("#!/bin/sh\necho hi\n")
        os.chmod(cmd, 0o644)  # no execute bit: even root may not exec it
    f = tmp_path / "l.yaml"
    f.write_text(f"nodes:\n  - executable: {sys.executable} {child}\n    name: a\n"
                 f"  - executable: {cmd}\n    name: b\n")
    assert main(["launch", str(f), "--grace-s", "5"]) == 1
    _one_error(capsys, "cannot start node", cmd)
