"""Subcommands of ``nd``: each module has ``add_parser(subparsers)`` and ``run(args) -> int``."""

from __future__ import annotations

import argparse
from typing import TypeAlias

#: What ``add_parser`` gets: the ``nd`` parser's subcommand action (``add_subparsers``).
Subparsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"


def graph_parser(subparsers: Subparsers, name: str, summary: str) -> argparse.ArgumentParser:
    """The parser of a command that joins the running graph: with ``--domain``, which the command passes
    to ``RosSession``."""
    parser = subparsers.add_parser(name, help=summary)
    parser.add_argument("--domain", type=int, help="ROS domain (default: the running nd run's)")
    return parser
