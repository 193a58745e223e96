"""``nd train SCENARIO``: train the scenario's DNN explicitly (also done on demand, cached, by the node)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from nd_common.errors import NdError
from nd_tools.commands import Subparsers

NAME = "train"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(NAME, help="train a scenario's dynamic neural network (weights .npz + report)")
    parser.add_argument("scenario", help="scenario name or path")
    parser.add_argument("-o", "--output", type=Path, metavar="DIR",
                        help="where to write dnn-<hash>.npz/.json (default: the trajectory node's cache_dir)")
    parser.add_argument("-p", dest="overrides", action="append", default=[], metavar="NODE.PARAM:=VALUE",
                        help="override a scenario parameter (repeatable)")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.scenario import load_scenario
    from nd_trajectory.config import TrajectoryConfig
    from nd_trajectory.training import train

    try:
        scenario = load_scenario(args.scenario, args.overrides)
        if "nd_trajectory" not in scenario.nodes:
            print(f"nd train: scenario {scenario.name} has no trajectory node", file=sys.stderr)
            return 2
        config: TrajectoryConfig = scenario.config("nd_trajectory")
        if config.source != "dnn":
            print(f"nd train: {scenario.name}'s trajectory source is {config.source!r}, not a DNN "
                  "(train it anyway with -p nd_trajectory.source:=dnn)", file=sys.stderr)
            return 2
        spec = config.spec()
        out_dir = args.output or Path(config.cache_dir).expanduser()
        start = time.perf_counter()
        weights = train(spec, out_dir)
    except NdError as error:
        print(f"nd train: {error}", file=sys.stderr)
        return 2
    report = json.loads(weights.with_suffix(".json").read_text())
    print(f"trained in {time.perf_counter() - start:.1f} s: {weights}")
    evaluation = report.get("evaluation", report)
    for name, task in evaluation.get("tasks", {}).items():
        print(f"  {name}: position RMS {task['position_rms'] * 1e3:.3f} mm, max {task['position_max'] * 1e3:.3f} mm")
    for key in ("frequency_error", "amplitude_error", "feedback_input_rms"):
        if key in evaluation:
            print(f"  {key}: {evaluation[key]:.3g}")
    return 0
