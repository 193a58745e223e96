"""The ``nd`` command: one entry point for the user's tools.

Each subcommand is a module of ``nd_tools.commands`` with ``NAME``, ``add_parser(subparsers)`` and
``run(args) -> int``; modules import ROS only inside ``run`` so ``nd --help`` stays fast. Errors the
tools raise on purpose (``NdError``) end the command with one line on stderr and exit code 1.
"""

from __future__ import annotations

import argparse
import os
import sys

from nd_common.errors import NdError
from nd_tools.commands import echo, info, play, plot, record, render, sweep, topics, train
from nd_tools.commands import run as run_command

COMMANDS = [run_command, sweep, train, topics, echo, record, play, info, plot, render]

EXIT_ERROR = 1
EXIT_INTERRUPTED = 130


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="nd", description="neuro-dynamic planning and control on ROS 2")
    subparsers = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(subparsers)
    args = parser.parse_args(argv)
    module = next(c for c in COMMANDS if args.command == c.NAME)
    try:
        code = module.run(args)
    except NdError as error:
        print(f"nd {args.command}: {error}", file=sys.stderr)
        code = EXIT_ERROR
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    except BrokenPipeError:  # `nd info BAG | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        code = 0
    sys.exit(code)


if __name__ == "__main__":
    main()
