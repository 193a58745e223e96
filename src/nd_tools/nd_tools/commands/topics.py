"""``nd topics [-t]``: the topics of the running graph (``ros2 topic list``)."""

from __future__ import annotations

import argparse

from nd_tools.commands import Subparsers, graph_parser

NAME = "topics"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = graph_parser(subparsers, NAME, "list the topics of the running graph")
    parser.add_argument("-t", "--show-types", action="store_true", help="also print each topic's type")
    parser.add_argument("--include-hidden-topics", action="store_true")
    parser.add_argument("--spin-time", type=float, default=3.0, metavar="S",
                        help="how long to listen for discovery (here it takes up to about 2.5 s)")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.ros_session import RosSession, discover_topics

    with RosSession("nd_topics", args.domain) as session:
        topics = discover_topics(session, max_s=args.spin_time + 2.0, min_s=args.spin_time,
                                 include_hidden=args.include_hidden_topics)
    for name, types in topics.items():
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0
