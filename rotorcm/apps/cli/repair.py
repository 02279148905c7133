"""``rotorcm repair``: salvage the complete chunks of an unfinished bag."""

from __future__ import annotations

import argparse
from pathlib import Path

from rotorcm.apps.cli._bagcli import bag_not_found, warnings_to_stderr

HELP = "salvage the complete chunks of an unfinished bag (writer killed)"
DESCRIPTION = (
    "Rewrite an unfinished bag (no summary or no metadata.yaml, e.g. after the recorder\n"
    "was killed) as a finished one holding every complete chunk. In place by default:\n"
    "the damaged files are kept beside the new one with the suffix .unfinished.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm repair``."""
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")
    parser.add_argument("-o", "--output", metavar="OUT", default=None,
                        help="write the repaired bag to this new directory instead")
    parser.add_argument("--compression", choices=["none", "zstd", "lz4"], default="none",
                        help="chunk compression of the rewritten file (default none)")
    parser.add_argument("--force", action="store_true",
                        help="rewrite even if the bag is already finished")


def validate(args: argparse.Namespace) -> str | None:
    """The bag must exist; the output must not."""
    if problem := bag_not_found(args.bag):
        return problem
    if args.output is not None and Path(args.output).exists():
        return f"output bag {args.output} already exists"
    return None


def run(args: argparse.Namespace) -> int:
    """Repair and report the counts."""
    from rotorcm.bag.repair import repair_bag

    with warnings_to_stderr():
        report = repair_bag(args.bag, output=args.output, compression=args.compression,
                            force=args.force)
    if report.was_finished:
        print(f"{report.path}: already finished ({report.message_count} messages); "
              "nothing to do")
        return 0
    print(f"repaired {report.path}: {report.message_count} messages recovered "
          f"in {len(report.topic_counts)} topics")
    for name, count in sorted(report.topic_counts.items()):
        print(f"  {name}: {count}")
    for problem in report.problems:
        print(f"  damage found: {problem}")
    for kept in report.kept_files:
        print(f"  original kept as {kept.name}")
    return 0
