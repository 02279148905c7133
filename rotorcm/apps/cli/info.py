"""``rotorcm info``: summarize a bag (topics, counts, rates, stored parameters)."""

from __future__ import annotations

import argparse

from rotorcm.apps.cli._bagcli import bag_not_found, quiet_bag_warnings

HELP = "summarize a bag (topics, counts, rates, stored parameters)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm info``."""
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")


def validate(args: argparse.Namespace) -> str | None:
    """The bag must exist."""
    return bag_not_found(args.bag)


def run(args: argparse.Namespace) -> int:
    """Print the summary; an unreadable bag raises BagError (exit 1)."""
    from rotorcm.bag.info import describe
    from rotorcm.bag.reader import BagReader

    with quiet_bag_warnings(), BagReader(args.bag) as reader:
        print(describe(reader))
    return 0
