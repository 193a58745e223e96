"""``nd run SCENARIO``: the orchestrator."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nd_common.errors import NdError
from nd_tools.commands import Subparsers

NAME = "run"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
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
    split = parser.add_argument_group(
        "a graph across hosts", "run the same command on every host, each with its own --nodes, and one ROS_DOMAIN_ID "
        "(--domain-id) for all; the hosts' orchestrators stop together")
    split.add_argument("--nodes", type=_node_list, metavar="NODE[,NODE...]",
                       help="start only these nodes of the scenario (e.g. nd_sim_bridge on the simulator host, "
                            "nd_trajectory,nd_ik,nd_control on the control computer)")
    split.add_argument("--record-on", default="nd_sim_bridge", metavar="NODE",
                       help="with --nodes: the recorder runs on the host that runs NODE (default nd_sim_bridge)")
    split.add_argument("--discovery", choices=("localhost", "subnet"),
                       help="DDS discovery range (ROS_AUTOMATIC_DISCOVERY_RANGE): localhost, the default, or subnet "
                            "(multicast on the LAN)")
    split.add_argument("--peers", type=_host_list, default=[], metavar="HOST[,HOST...]",
                       help="the other hosts, contacted by unicast (ROS_STATIC_PEERS; no multicast)")
    split.add_argument("--domain-id", type=int, metavar="N", help="ROS_DOMAIN_ID of the run (0-101)")
    split.add_argument("--peer-timeout", type=float, default=5.0, metavar="S",
                       help="with --nodes: stop when another host has been silent this long (default 5 s)")
    # nd sweep: stop as on Ctrl-C when the process that started this run is gone
    parser.add_argument("--parent-pid", type=int, help=argparse.SUPPRESS)
    return parser


def _node_list(text: str) -> list[str]:
    return [n.strip() for n in text.split(",") if n.strip()]


def _host_list(text: str) -> list[str]:
    return [h.strip() for h in text.replace(";", ",").split(",") if h.strip()]


def run(args: argparse.Namespace) -> int:
    from nd_tools.orchestrator import Orchestrator, RunOptions

    try:
        orchestrator = Orchestrator(RunOptions(
            scenario=args.scenario, duration_s=args.duration, output_dir=args.output, mode=args.mode,
            composed=args.composed, record=False if args.no_record else None, gui=args.gui,
            overrides=args.overrides, quiet=args.quiet, nodes=args.nodes, record_on=args.record_on,
            discovery=args.discovery, peers=args.peers, domain_id=args.domain_id, peer_timeout_s=args.peer_timeout,
            parent_pid=args.parent_pid))
    except NdError as error:
        print(f"nd run: {error}", file=sys.stderr)
        return 2
    return orchestrator.run()
