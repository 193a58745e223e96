"""``nd plot BAG -o DIR``: the thesis-style figures of a run, from its recording alone."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "plot"


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(NAME, help="plot a recording (PNG figures)")
    parser.add_argument("bag", help="bag folder or .mcap file")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="folder for the PNG files")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.plots import plot_run

    figures = plot_run(args.bag, args.output)
    for path in figures:
        print(path)
    if not figures:
        print("nd plot: nothing to plot (none of the graph's topics are in the recording)")
    return 0
