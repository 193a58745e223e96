"""The robot-model parameters a node with a Pinocchio model has (nd_ik, nd_control): ``robot.urdf``,
``robot.floating_base`` and ``joints``, as one configuration record, and the model they name."""

from __future__ import annotations

from dataclasses import dataclass

from nd_common.config_records import ConfigRecord, nested, setting
from nd_common.errors import ConfigError
from nd_model.robot_model import ModelError, RobotModel


@dataclass(frozen=True)
class RobotFile(ConfigRecord):
    """``robot.*``: the URDF and its root."""

    urdf: str = setting("three_link/three_link.urdf", "URDF of the node's robot model, absolute or relative to "
                        "nd_model/robots")
    floating_base: bool = setting(False, "the model's root is a free flyer (humanoids)")


@dataclass(frozen=True)
class ModelParams(ConfigRecord):
    """The model of a node: ``robot.*`` and the joints it works on."""

    robot: RobotFile = nested(RobotFile)
    joints: tuple[str, ...] = setting([""], "the node's joints, in order; [''] = every actuated joint of the model")

    @property
    def joint_names(self) -> tuple[str, ...] | None:
        """The configured joints, or None for every actuated joint."""
        return tuple(n for n in self.joints if n) or None

    def load(self, node: str) -> RobotModel:
        """The model these parameters name; a ConfigError names ``<node>.robot.urdf`` or ``<node>.joints``."""
        from nd_model.robots import resolve_urdf

        urdf = resolve_urdf(self.robot.urdf, f"{node}.robot.urdf")
        try:
            return RobotModel(urdf, floating_base=self.robot.floating_base, joint_names=self.joint_names)
        except ModelError as error:
            raise ConfigError(f"{node}.joints", str(error)) from error
