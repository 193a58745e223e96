"""Typed, ROS-free records of what flows between the nodes.

The node adapters convert messages to these at the boundary (``nd_common.msgs``); the math
modules only ever see these and numpy arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _vec(values: ArrayLike | None, size: int) -> NDArray[np.float64]:
    array = np.zeros(size) if values is None else np.asarray(values, dtype=float).reshape(size)
    return array


@dataclass
class TaskSample:
    """Desired (or measured) state of one named task at one instant.

    ``position`` (m) and ``quaternion_xyzw`` are the task frame's pose in the reference frame;
    velocities and accelerations are the twist and its derivative expressed in that frame.
    Tasks that use only part of the pose (a COM, a planar end effector) leave the rest at
    identity / zero.
    """

    name: str
    position: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    quaternion_xyzw: NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    linear_velocity: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    angular_velocity: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    linear_acceleration: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    angular_acceleration: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        self.position = _vec(self.position, 3)
        self.quaternion_xyzw = _vec(self.quaternion_xyzw, 4)
        self.linear_velocity = _vec(self.linear_velocity, 3)
        self.angular_velocity = _vec(self.angular_velocity, 3)
        self.linear_acceleration = _vec(self.linear_acceleration, 3)
        self.angular_acceleration = _vec(self.angular_acceleration, 3)


@dataclass
class ViaPoint:
    """The next via point of a via-point planner: the tasks' poses to reach at ``time_ns``."""

    time_ns: int
    tasks: dict[str, TaskSample]


@dataclass
class TaskReference:
    """All tasks of a scenario at one stamp, expressed in ``frame_id``; optionally the next via
    point (chapter-5 planners), announced ahead so that planning is never late."""

    stamp_ns: int
    frame_id: str
    tasks: dict[str, TaskSample]
    via_point: ViaPoint | None = None


@dataclass
class JointMotion:
    """Positions (rad) and velocities (rad/s) of named joints at one stamp: what a joint sample and a
    joint reference both carry, in that order, before their own last field."""

    stamp_ns: int
    names: tuple[str, ...]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]


@dataclass
class JointSample(JointMotion):
    """Measured joint positions, velocities and efforts (N m) at one stamp."""

    effort: NDArray[np.float64]


@dataclass
class JointReference(JointMotion):
    """Desired joint positions, velocities and accelerations (rad/s^2) at one stamp."""

    acceleration: NDArray[np.float64]
