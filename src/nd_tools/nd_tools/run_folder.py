"""What a recording's run folder says about the robot: ``nd run`` writes ``params.yaml`` (the exact
parameters the nodes were started with) and ``scenario.yaml`` beside ``bag/``; the simulator's
section of either names the URDF, whether the base is fixed, the start pose and the contact links.

Used by ``nd render`` (which robot to draw) and by the plots (which links are the feet), so a bag
needs nothing but its run folder.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from nd_common.errors import NdError
from nd_common.params import flatten
from nd_sim_bridge.config import BridgeConfig, initial_state

BRIDGE = "nd_sim_bridge"
PARAMS_FILES = ("params.yaml", "scenario.yaml")


class RunFolderError(NdError):
    """A run folder (or the bag in it) does not say what it needs to."""


def run_folder(bag: str | Path) -> Path:
    """The run folder of a bag: the parent of the bag folder (``RUN/bag``), or of the folder holding a
    bare ``.mcap`` (``RUN/bag/bag_0.mcap``)."""
    path = Path(bag)
    folder = path.parent if path.is_file() else path
    return folder.parent


def bridge_config(bag: str | Path) -> tuple[BridgeConfig, Path] | None:
    """The simulator's configuration from the run folder (params.yaml first, then scenario.yaml),
    with the file it came from; None when neither file is there or names the bridge."""
    from nd_tools.scenario import node_schema, read_yaml

    folder = run_folder(bag)
    for name in PARAMS_FILES:
        path = folder / name
        if not path.is_file():
            continue
        document = read_yaml(path.read_text()) or {}
        section = document.get(BRIDGE) if isinstance(document, dict) else None
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            continue
        values = flatten(section["ros__parameters"])
        return BridgeConfig.from_snapshot(node_schema(BRIDGE).validate(values)), path
    return None


@dataclass(frozen=True)
class RobotDescription:
    """The simulated robot of a run, as the bridge loaded it (the nominal URDF: a perturbed plant's
    masses do not change what it looks like)."""

    urdf: Path
    fixed_base: bool = True
    base_position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_orientation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    initial_positions: dict[str, float] = field(default_factory=dict)
    ground_plane: bool = False
    contact_links: tuple[str, ...] = ()

    @classmethod
    def from_config(cls, config: BridgeConfig) -> RobotDescription:
        from nd_model.robots import resolve_urdf, urdf_names

        robot = config.robot
        if not robot.urdf:
            raise RunFolderError("the run simulated no robot (nd_sim_bridge.robot.urdf is empty)")
        urdf = resolve_urdf(robot.urdf, "nd_sim_bridge.robot.urdf")
        joints = tuple(n for n in robot.joints if n) or urdf_names(urdf, "nd_sim_bridge.robot.urdf").joints
        position, orientation = robot.base_position_m, robot.base_orientation_xyzw  # lengths: the schema's
        return cls(urdf=urdf, fixed_base=robot.fixed_base, base_position_m=(position[0], position[1], position[2]),
                   base_orientation_xyzw=(orientation[0], orientation[1], orientation[2], orientation[3]),
                   initial_positions=initial_state(config, joints)[0], ground_plane=config.world.ground_plane,
                   contact_links=tuple(link for link in config.contacts.links if link))

    @property
    def foot_model(self) -> tuple[Path, tuple[str, ...]] | None:
        """(URDF, contact links) of a floating-base robot: what the feet's world positions need."""
        if self.fixed_base or not self.contact_links:
            return None
        return self.urdf, self.contact_links


def robot_description(bag: str | Path) -> RobotDescription | None:
    """The robot of the bag's run folder, or None when the folder has no simulator parameters."""
    found = bridge_config(bag)
    return RobotDescription.from_config(found[0]) if found is not None else None
