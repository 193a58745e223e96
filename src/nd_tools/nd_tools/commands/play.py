"""``nd play BAG``: republish a recording's serialized messages at the recorded timing."""

from __future__ import annotations

import argparse
import sys

from nd_tools.commands import Subparsers, graph_parser

NAME = "play"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = graph_parser(subparsers, NAME, "replay a recording onto the graph (serialized bytes, recorded QoS)")
    parser.add_argument("bag", help="bag folder or .mcap file")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="replay only these topics")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="playback speed factor")
    parser.add_argument("--clock", type=float, nargs="?", const=40.0, default=0.0, metavar="HZ",
                        help="publish /clock from the bag's time at HZ (default 40) instead of the recorded /clock")
    parser.add_argument("--delay", type=float, default=0.5, metavar="S",
                        help="wait after creating the publishers (and after --wait-for-subscribers), for discovery")
    parser.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S",
                        help="wait up to S seconds until every replayed topic has a subscriber")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.player import play_bag
    from nd_tools.ros_session import RosSession

    with RosSession("nd_play", args.domain) as session:
        counts = play_bag(session, args.bag, args.topics, args.rate, args.clock, args.delay,
                          args.wait_for_subscribers)
    print(f"nd play: published {sum(counts.values())} messages on {len(counts)} topics", file=sys.stderr)
    return 0
