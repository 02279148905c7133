"""Entry point of the ``rotorcm`` console script."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from types import ModuleType

from rotorcm import __version__
from rotorcm.errors import NotAvailableError, RotorcmError

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: subcommand name -> module under rotorcm.apps.cli (``import`` is a keyword: module ``import_``)
SUBCOMMANDS: dict[str, str] = {
    "simulate": "simulate",
    "analyze": "analyze",
    "record": "record",
    "play": "play",
    "info": "info",
    "repair": "repair",
    "import": "import_",
    "report": "report",
    "sweep": "sweep",
    "study": "study",
    "identify": "identify",
    "launch": "launch",
    "bags": "bags",
    "demo": "demo",
}


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"rotorcm.apps.cli.{SUBCOMMANDS[name]}")


def build_parser() -> argparse.ArgumentParser:
    """Parser with one sub-parser per subcommand."""
    parser = argparse.ArgumentParser(
        prog="rotorcm",
        description="Condition monitoring of rotor-bearing systems: simulate, record, "
        "replay and diagnose vibration (ROS 2 Jazzy).",
    )
    parser.add_argument("--version", action="version", version=f"rotorcm {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        module = _load(name)
        p = sub.add_parser(name, help=module.HELP, description=getattr(module, "DESCRIPTION",
                                                                        module.HELP),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``rotorcm`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 1
    module = args._module
    problem = module.validate(args)
    if problem:
        print(f"ERROR: {problem}", file=sys.stderr)
        return 1
    try:
        return int(module.run(args) or 0)
    except NotAvailableError as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 2
    except RotorcmError as exc:
        print(f"ERROR: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # the file system refused (permissions, disk full, not a dir)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"ERROR: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
