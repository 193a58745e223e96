"""The parameters every nd_* node has (``mode``, statistics, heartbeat, test delays), as one
configuration record. ROS-free: the orchestrator validates them with each node's own."""

from __future__ import annotations

from dataclasses import dataclass

from nd_common.config_records import ConfigRecord, nested, setting


@dataclass(frozen=True)
class DebugParams(ConfigRecord):
    """``debug.*``: test-only delays."""

    start_delay_s: float = setting(0.0, "test only: wait this long after joining the graph, before creating any "
                                   "publisher (a node that is slow to start, e.g. while it trains)", minimum=0.0)
    compute_delay_s: float = setting(0.0, "test only: sleep this long in every timed tick (a node slower than the "
                                     "control period)", minimum=0.0)


@dataclass(frozen=True)
class NodeParams(ConfigRecord):
    """What every node understands."""

    mode: str = setting("lockstep", "lockstep: answer every stamp of the bridge; realtime: use the latest inputs",
                        choices=("lockstep", "realtime"))
    stats_path: str = setting("", "if set, a JSON file with message counts and node statistics written at shutdown")
    heartbeat_path: str = setting("", "if set, a file touched while the node makes progress (its executor runs, it "
                                  "computes ticks): a supervisor tells a frozen process from a waiting one by its age")
    heartbeat_period_s: float = setting(0.2, "touch the heartbeat file at most this often (wall time)", minimum=0.01)
    ready_inputs_timeout_s: float = setting(20.0, "the node says it is ready once every required input has a matched "
                                            "publisher, or after this long (wall time, with a warning naming them)",
                                            name="ready.inputs_timeout_s", minimum=0.0)
    debug: DebugParams = nested(DebugParams)


@dataclass(frozen=True)
class NoParams(ConfigRecord):
    """The configuration of a node with only the common parameters."""


#: The schema entries of NodeParams.
COMMON_PARAMS = NodeParams.params()
