"""The trajectory node's configuration, declared once as a frozen record (``TrajectoryConfig``; the
parameter schema ``PARAMS`` derives from it; the DNN's record is ``nd_trajectory.spec_params``'s) and
``preflight``, the orchestrator's check before any process starts. ROS-free: nd_tools reads it
without importing the node."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from nd_common.config_records import ConfigRecord, named_groups, nested, setting
from nd_common.errors import ConfigError
from nd_trajectory.dnn import KERNELS
from nd_trajectory.gait import TOUCHDOWN_WAITS, GaitConfig
from nd_trajectory.spec import DnnSpec
from nd_trajectory.spec_params import DnnParams
from nd_trajectory.task_pose import COORDINATES


@dataclass(frozen=True)
class OutputParams(ConfigRecord):
    """``output.<task>.*``: how one task's curve is published."""

    coordinates: tuple[str, ...] = setting(["x", "y"], f"what the task's curve components are, in order; from "
                                           f"{COORDINATES}")


@dataclass(frozen=True)
class WalkParams(ConfigRecord):
    """``walk.*``"""

    enabled: bool = setting(False, "walk (thesis 8.5.2): the DNN's gait curves (tasks left_foot, right_foot, com) "
                            "become com, torso, swing_foot [, left_hand, right_hand] in the current support foot's "
                            "frame, switching at touchdown")
    arm_swing: bool = setting(False, "gait 2: also publish left_hand and right_hand (x follows the swing-foot x curve)")
    confirm_contacts: bool = setting(True, "a switch needs the swing foot's contact on /nd_sim/contacts (the gait "
                                     "waits)")
    touchdown_timeout_s: float = setting(1.0, "longest wait for the touchdown contact; then the switch is forced "
                                         "(counted)", minimum=0.0)
    touchdown_wait: str = setting("gait_clock", "what waits for a late touchdown: gait_clock (every reference "
                                  "stands still) or swing_foot (the gait clock and the COM go on, the swing foot's "
                                  "target is held where the wait began, the support switch waits)",
                                  choices=TOUCHDOWN_WAITS)
    reach_down_m_s: float = setting(0.0, "while waiting for a late touchdown, lower the swing foot's target at this "
                                    "speed (0 = hold it at the plan)", minimum=0.0)
    reach_down_max_m: float = setting(0.03, "... at most this far below the plan", minimum=0.0)
    left_foot_frame: str = setting("l_foot", "left foot link (support frame, contact name)")
    right_foot_frame: str = setting("r_foot", "right foot link (support frame, contact name)")
    world_frame: str = setting("world", "frame of the planned footstep markers")


@dataclass(frozen=True)
class TrajectoryConfig(ConfigRecord):
    """The trajectory node's configuration; ``dnn``: the DNN's record (``nd_trajectory.spec_params``; its
    keys are at the root: ``oscillator.*``, ``tasks``, ``task.<name>.*``, ...)."""

    NODE = "nd_trajectory"

    source: str = setting("dnn", "dnn: the trained network; analytic: the curves themselves at phase omega t",
                          choices=("dnn", "analytic"))
    frame_id: str = setting("base_link", "frame the tasks are expressed in")
    support_foot: str = setting("", "published once on /nd_trajectory/support_foot (latched); '' = not published")
    output: Mapping[str, OutputParams] = named_groups(OutputParams)
    hold_until_s: float = setting(0.0, "publish the source's start (with zero rates) until this time, then run it "
                                  "(e.g. a humanoid stands after its harness release before the motion starts)",
                                  minimum=0.0)
    approach_wait: bool = setting(False, "hold the start until /nd_ik/approach says when the IK's approach to it "
                                  "ends (the orchestrator sets it when nd_ik runs); lock-step waits for that message "
                                  "before tick 1", name="approach.wait")
    via_per_cycle: int = setting(0, "via points per cycle announced ahead for via-point planners; 0 = none",
                                 name="via.per_cycle", minimum=0)
    kernel: str = setting("fused", "fused: the DNN step's compiled kernels (nd_trajectory.dnn_kernels); numpy: the "
                          "reference implementation (same equations, ~40 numpy calls per RK4 substep)", choices=KERNELS)
    rate_divisor: int = setting(1, "step the source every n-th tick; in between its last output is extrapolated at "
                                "constant acceleration (nd_trajectory.rate_divisor); walking and via points need 1",
                                minimum=1)
    cache_dir: str = setting("~/.cache/nd_trajectory", "trained networks are cached here by a hash of their spec")
    weights_path: str = setting("", "if set, the trained network is also saved here (.npz, no pickle)")
    walk: WalkParams = nested(WalkParams)
    dnn: DnnParams = nested(DnnParams, name="")

    def spec(self) -> DnnSpec:
        """The DNN spec of the ``dnn`` record (nd_trajectory.spec parses it)."""
        return DnnSpec.from_params(self.dnn)

    def gait(self) -> GaitConfig:
        """The walk of the gait curves (``gait.*``; defaults for the keys not given)."""
        return self.dnn.gait.config()


#: The node's configuration record and its parameter schema (derived from it).
CONFIG = TrajectoryConfig
PARAMS = TrajectoryConfig.params()


def output_coordinates(config: TrajectoryConfig, spec: DnnSpec) -> dict[str, tuple[str, ...]]:
    """What each task's curve components are (``output.<task>.coordinates``), checked against its curve."""
    coordinates: dict[str, tuple[str, ...]] = {}
    for task in spec.tasks:
        output = config.output.get(task.name)
        coords = output.coordinates if output is not None else ()
        if len(coords) != task.curve.dimension or any(c not in COORDINATES for c in coords):
            raise ConfigError(f"nd_trajectory.output.{task.name}.coordinates",
                              f"needs {task.curve.dimension} names from {COORDINATES}, got {list(coords)}")
        coordinates[task.name] = coords
    return coordinates


def check_rate_divisor(config: TrajectoryConfig) -> None:
    """A divided rate needs a source that is only ever advanced tick by tick: not the walk (its support
    switches decide per tick), not via points (computed ahead on a copy of the source)."""
    if config.rate_divisor > 1 and (config.walk.enabled or config.via_per_cycle):
        raise ConfigError("nd_trajectory.rate_divisor", f"is {config.rate_divisor}; walking (walk.enabled) and "
                          "via points (via.per_cycle) need 1")


def preflight(config: TrajectoryConfig) -> None:
    """The orchestrator's check before any process starts: the DNN spec, the output mapping, the rate divisor."""
    output_coordinates(config, config.spec())
    check_rate_divisor(config)
