"""``nd plot BAG -o DIR``: the thesis-style figures of a run, from its recording alone."""

from __future__ import annotations

import argparse
from pathlib import Path

from nd_tools.commands import Subparsers

NAME = "plot"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(NAME, help="plot a recording (PNG figures); several recordings: compare them")
    parser.add_argument("bag", nargs="+", help="bag folder(s) or .mcap file(s); LABEL=BAG names a run in comparisons")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="folder for the PNG files")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.plots import plot_comparison, plot_run

    if len(args.bag) == 1:
        figures = plot_run(args.bag[0].split("=", 1)[-1], args.output)
    else:
        runs = {}
        for item in args.bag:
            label, _, path = item.rpartition("=")
            runs[label or Path(path).resolve().parent.name] = path
        figures = plot_comparison(runs, args.output)
    for path in figures:
        print(path)
    if not figures:
        print("nd plot: nothing to plot (none of the graph's topics are in the recording)")
    return 0
