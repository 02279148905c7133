"""The rotorcm CLI: every subcommand has --help; usage errors are one-liners."""

from __future__ import annotations

import pytest

from rotorcm.apps.cli.main import SUBCOMMANDS, main


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_help_for_every_subcommand(name, capsys):
    """``rotorcm <name> --help`` prints usage and exits 0."""
    with pytest.raises(SystemExit) as info:
        main([name, "--help"])
    assert info.value.code == 0
    assert f"rotorcm {name}" in capsys.readouterr().out


def test_no_command_prints_help_and_fails(capsys):
    """Bare ``rotorcm`` lists the subcommands and exits 1."""
    assert main([]) == 1
    out = capsys.readouterr().out
    assert all(name in out for name in SUBCOMMANDS)


def test_console_script_installed():
    """The console scripts exist in the venv."""
    import shutil
    import sys
    from pathlib import Path

    bindir = Path(sys.executable).parent
    for script in ("rotorcm", "rotor_sim_node", "fault_analyzer_node"):
        assert (bindir / script).exists() or shutil.which(script), script
