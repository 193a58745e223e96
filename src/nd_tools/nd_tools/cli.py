"""The ``nd`` command: one entry point for the user's tools."""

from __future__ import annotations

import argparse
import sys

from nd_tools.commands import run as run_command

COMMANDS = [run_command]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="nd", description="neuro-dynamic planning and control on ROS 2")
    subparsers = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(subparsers)
    args = parser.parse_args(argv)
    module = next(c for c in COMMANDS if args.command == c.NAME)
    sys.exit(module.run(args))


if __name__ == "__main__":
    main()
