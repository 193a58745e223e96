"""``nd record``: record topics of the running graph into a rosbag2 bag (``ros2 bag record``)."""

from __future__ import annotations

import argparse
from datetime import datetime
from pathlib import Path

from nd_tools.commands import Subparsers, graph_parser

NAME = "record"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = graph_parser(subparsers, NAME, "record topics into a rosbag2 bag (MCAP)")
    parser.add_argument("topics_positional", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-a", "--all", action="store_true", help="record every topic (re-discovered periodically)")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC", help="topics to record")
    parser.add_argument("-e", "--regex", default="", help="also record topics matching this regular expression")
    parser.add_argument("-x", "--exclude", "--exclude-regex", dest="exclude", default="", metavar="REGEX",
                        help="do not record topics matching this regular expression")
    parser.add_argument("-o", "--output", type=Path, help="bag folder to create (default rosbag2_<date>)")
    parser.add_argument("-d", "--duration", type=float, default=0.0, metavar="S", help="stop after S seconds")
    parser.add_argument("--compression", choices=("none", "zstd"), default="none", help="MCAP chunk compression")
    parser.add_argument("--chunk-size", type=int, default=768 * 1024, metavar="BYTES")
    parser.add_argument("--include-hidden-topics", action="store_true")
    return parser


def run(args: argparse.Namespace) -> int:
    import os
    import sys

    from nd_common.env import DOMAIN_ID_VAR
    from nd_tools.recorder_node import run_recorder
    from nd_tools.ros_session import CommandError, choose_domain

    topics = [*args.topics_positional, *args.topics]
    if not (args.all or topics or args.regex):
        raise CommandError("say what to record: -a (all topics), topics, or -e REGEX")
    output = args.output or Path(datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    domain, lease, how = choose_domain(args.domain)
    os.environ[DOMAIN_ID_VAR] = str(domain)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    print(f"nd record: ROS_DOMAIN_ID={domain} ({how}) -> {output}", file=sys.stderr, flush=True)
    # Explicit topics are waited for, so `-d S` records S seconds of them (discovery takes a moment).
    overrides = {"output_dir": str(output), "topics": [] if args.all else topics, "regex": args.regex,
                 "expected_topics": [] if args.all else topics,
                 "exclude_regex": args.exclude, "compression": args.compression,
                 "chunk_size_bytes": args.chunk_size, "duration_s": float(args.duration),
                 "include_hidden_topics": args.include_hidden_topics, "mode": "realtime"}
    try:
        return run_recorder(args=[], overrides=overrides)
    finally:
        if lease is not None:
            lease.release()
