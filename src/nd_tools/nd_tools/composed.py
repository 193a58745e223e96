"""All graph nodes in one process on one executor (``nd run --composed``).

The nodes are the same classes as in the multi-process graph and read the same parameter file;
in lock-step the results are identical, only faster (no inter-process hops).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from nd_common.node import run_nodes
from nd_tools.scenario import NODE_MODULES


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    own = argv[: len(argv) - len(ros_args)]
    parser = argparse.ArgumentParser(prog="python -m nd_tools.composed")
    parser.add_argument("--nodes", required=True, help="comma-separated graph nodes, e.g. nd_sim_bridge,nd_control")
    args = parser.parse_args(own)
    classes = []
    for name in args.nodes.split(","):
        if name not in NODE_MODULES:
            parser.error(f"unknown node {name!r}; known: {sorted(NODE_MODULES)}")
        classes.append(importlib.import_module(NODE_MODULES[name]).NODE_CLASS)
    sys.exit(run_nodes(classes, [sys.argv[0], *ros_args]))


if __name__ == "__main__":
    main()
