"""``nd run SCENARIO``: the orchestrator."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nd_common.errors import NdError

NAME = "run"


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(NAME, help="run a scenario: start the graph, record, write metrics and plots")
    parser.add_argument("scenario", help="scenario name (config/<name>.yaml) or a path to a scenario YAML")
    parser.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default: the scenario's)")
    parser.add_argument("-o", "--output", type=Path, metavar="DIR", help="run folder (default runs/<scenario>-<time>)")
    parser.add_argument("--mode", choices=("lockstep", "realtime"), help="timing mode (default: the scenario's)")
    parser.add_argument("--composed", action="store_true", help="all nodes in one process, one executor")
    parser.add_argument("--no-record", action="store_true", help="do not record a bag")
    parser.add_argument("--gui", action="store_true", help="PyBullet GUI instead of DIRECT")
    parser.add_argument("-p", dest="overrides", action="append", default=[], metavar="NODE.PARAM:=VALUE",
                        help="override a scenario parameter (repeatable), e.g. -p nd_control.controller.type:=pd")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.orchestrator import Orchestrator, RunOptions

    try:
        orchestrator = Orchestrator(RunOptions(
            scenario=args.scenario, duration_s=args.duration, output_dir=args.output, mode=args.mode,
            composed=args.composed, record=False if args.no_record else None, gui=args.gui,
            overrides=args.overrides, quiet=args.quiet))
    except NdError as error:
        print(f"nd run: {error}", file=sys.stderr)
        return 2
    return orchestrator.run()
