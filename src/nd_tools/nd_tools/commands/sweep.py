"""``nd sweep SCENARIO -p node.param:=a,b,c ... -o DIR``: a grid of runs on Dask (``nd_tools.sweep``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from nd_tools.commands import Subparsers

NAME = "sweep"


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return value


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        NAME, help="run a grid of parameter values as nd runs on a Dask cluster (resumable; table and plot)",
        description="Every combination of the -p lists (times --repeat) is one `nd run` in DIR/runs/<values>/, "
                    "each with its own ROS domain; finished runs are skipped when the same sweep is started again.")
    parser.add_argument("scenario", help="scenario name (config/<name>.yaml) or a path to a scenario YAML")
    parser.add_argument("-p", dest="grid", action="append", default=[], required=True, metavar="NODE.PARAM:=A,B,...",
                        help="a swept parameter and its values (repeatable: the grid is the product), "
                             "e.g. -p nd_control.nac.f:=100,200,300")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="the sweep's folder")
    parser.add_argument("--repeat", type=_positive, default=1, metavar="N", help="runs per grid point (default 1)")
    parser.add_argument("--jobs", type=_positive, metavar="N",
                        help="runs at a time: the LocalCluster's workers (default: one per CPU); with --scheduler, "
                             "at most N submitted at once (default: as many as the cluster takes)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786",
                        help="a running Dask scheduler (workers started with the project installed, DIR shared)")
    parser.add_argument("--metric", action="append", metavar="DOTTED.PATH",
                        help="metrics.json entries for the table and plot (repeatable or comma-separated), e.g. "
                             "tasks.ee.position_rms_m; default real_time_factor, joints.tracking_rms_rad_all")
    parser.add_argument("--duration", type=float, metavar="S", help="simulated seconds of every run")
    parser.add_argument("--mode", choices=("lockstep", "realtime"), help="timing mode of every run")
    parser.add_argument("--no-record", action="store_true", help="runs without a bag (metrics from node stats only)")
    parser.add_argument("--composed", action="store_true", help="each run's nodes in one process")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_tools.sweep import SweepOptions, parse_metrics, run_sweep

    run_args = []
    if args.duration is not None:
        run_args += ["--duration", repr(args.duration)]
    if args.mode:
        run_args += ["--mode", args.mode]
    if args.no_record:
        run_args.append("--no-record")
    if args.composed:
        run_args.append("--composed")
    return run_sweep(SweepOptions(scenario=args.scenario, grid_specs=args.grid, output_dir=args.output,
                                  repeat=args.repeat, jobs=args.jobs, scheduler=args.scheduler,
                                  metrics=parse_metrics(args.metric), run_args=run_args, quiet=args.quiet))
