"""``nd echo TOPIC``: print the messages of a topic as YAML documents (``ros2 topic echo``)."""

from __future__ import annotations

import argparse
import signal
import time
from typing import Any

from nd_tools.commands import Subparsers, graph_parser

NAME = "echo"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = graph_parser(subparsers, NAME, "print a topic's messages (YAML, like ros2 topic echo)")
    parser.add_argument("topic")
    parser.add_argument("--once", action="store_true", help="print one message and exit")
    parser.add_argument("--field", metavar="A.B", help="print only this (nested) field")
    parser.add_argument("--csv", action="store_true", help="one comma-separated row per message")
    parser.add_argument("--no-arr", action="store_true", help="abbreviate arrays")
    parser.add_argument("--timeout", type=float, default=10.0, metavar="S",
                        help="give up if the topic has no publisher, or (with --once) no message, within S s")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools import msgdefs
    from nd_tools.msg_yaml import message_csv, message_yaml
    from nd_tools.ros_qos import record_from_rclpy, request_for_offers
    from nd_tools.ros_session import CommandError, RosSession, wait_for_publishers

    stop = {"requested": False}
    previous = signal.signal(signal.SIGINT, lambda *_: stop.update(requested=True))
    printed = 0
    try:
        with RosSession("nd_echo", args.domain) as session:
            type_name, publishers = wait_for_publishers(session, args.topic, args.timeout)
            msg_class = msgdefs.message_class(type_name)
            qos = request_for_offers([record_from_rclpy(p.qos_profile) for p in publishers], depth=10)
            queue: list[Any] = []
            session.node.create_subscription(msg_class, args.topic, queue.append, qos)
            started = time.monotonic()
            while session.ok() and not stop["requested"]:
                session.spin_once(0.05)
                while queue:
                    msg = queue.pop(0)
                    if args.csv:
                        print(message_csv(msg, args.field, args.no_arr), flush=True)
                    else:
                        print(message_yaml(msg, args.field, args.no_arr) + "---", flush=True)
                    printed += 1
                    if args.once:
                        return 0
                if args.once and time.monotonic() - started > args.timeout:
                    raise CommandError(f"no message on {args.topic} within {args.timeout:g} s", topic=args.topic)
    except BrokenPipeError:
        return 0
    finally:
        signal.signal(signal.SIGINT, previous)
    return 0 if printed or not args.once else 1


