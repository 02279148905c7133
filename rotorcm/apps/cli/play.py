"""``rotorcm play``: replay a bag onto ROS 2 topics with recorded timing and QoS."""

from __future__ import annotations

import argparse

from rotorcm.apps.cli._bagcli import (
    add_domain_argument,
    bag_not_found,
    ros_context,
    stop_on_signals,
    warnings_to_stderr,
)

HELP = "replay a bag onto ROS 2 topics with recorded timing and QoS"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``rotorcm play``."""
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")
    speed = parser.add_mutually_exclusive_group()
    speed.add_argument("-r", "--rate", type=float, default=1.0,
                       help="playback speed factor (default 1.0)")
    speed.add_argument("--as-fast-as-possible", action="store_true",
                       help="ignore the recorded timing")
    parser.add_argument("--clock", nargs="?", type=float, const=40.0, default=0.0,
                        metavar="HZ", help="publish /clock at HZ (default 40 Hz if given)")
    parser.add_argument("-l", "--loop", action="store_true", help="replay until Ctrl-C")
    parser.add_argument("--topics", nargs="+", default=None, metavar="TOPIC",
                        help="only these recorded topics")
    parser.add_argument("--remap", nargs="+", default=[], metavar="OLD:=NEW",
                        help="publish recorded topic OLD as NEW")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    parser.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                        help="wait up to S s for every topic to have a subscriber")
    add_domain_argument(parser)


def validate(args: argparse.Namespace) -> str | None:
    """Existing bag, positive rate, non-negative offsets."""
    if problem := bag_not_found(args.bag):
        return problem
    if not args.rate > 0:
        return f"invalid --rate {args.rate}: allowed > 0"
    if not args.start_offset >= 0:
        return f"invalid --start-offset {args.start_offset}: allowed >= 0 s"
    if not args.clock >= 0:
        return f"invalid --clock {args.clock}: allowed >= 0 Hz"
    for item in args.remap:
        if ":=" not in item or item.startswith(":=") or item.endswith(":="):
            return f"invalid --remap {item!r}: expected OLD:=NEW"
    return None


def run(args: argparse.Namespace) -> int:
    """Play (blocking) and print what was published."""
    from rotorcm.ros.player import Player, parse_remaps

    with warnings_to_stderr(), ros_context(args.domain_id, args.ros_args) as ctx:
        player = Player(args.bag, rate=args.rate, as_fast_as_possible=args.as_fast_as_possible,
                        clock_hz=args.clock, loop=args.loop, topics=args.topics,
                        remap=parse_remaps(args.remap), start_offset_s=args.start_offset,
                        context=ctx)
        try:
            with stop_on_signals(player.stop):
                if args.wait_for_subscribers > 0:
                    player.wait_for_subscribers(args.wait_for_subscribers)
                stats = player.play()
        finally:
            player.destroy_node()
    print(f"played {stats.message_count} messages in {stats.elapsed_s:.3f} s "
          f"({stats.loops} pass{'es' if stats.loops != 1 else ''})")
    for name, count in sorted(stats.published.items()):
        print(f"  {name}: {count}")
    for name, reason in sorted(stats.skipped_topics.items()):
        print(f"  skipped {name}: {reason}")
    return 0
