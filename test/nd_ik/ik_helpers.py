"""Shared fixtures of the nd_ik tests: the three-link arm, its tasks, analytic appendix-A kinematics, a circle."""

from __future__ import annotations

import numpy as np

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy
from nd_ik.tasks import FrameTask, TaskStack
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
LENGTHS = np.array([1.0, 0.8, 0.6])


def arm() -> RobotModel:
    return RobotModel(URDF)


def square_task() -> TaskStack:
    return TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y", "rz"))])


def position_task() -> TaskStack:
    return TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y"))])


def analytic_jacobian(q: np.ndarray) -> np.ndarray:
    """Appendix A, 3 x 3 (rows x, y, theta)."""
    angles = np.cumsum(q)
    s, c = LENGTHS * np.sin(angles), LENGTHS * np.cos(angles)
    return np.array([[-s[j:].sum() for j in range(3)], [c[j:].sum() for j in range(3)], [1.0, 1.0, 1.0]])


def analytic_jacobian_rate(q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """d/dt of appendix A's J: d(-a sin(phi))/dt = -a cos(phi) phidot etc."""
    angles, rates = np.cumsum(q), np.cumsum(qdot)
    c, s = LENGTHS * np.cos(angles) * rates, LENGTHS * np.sin(angles) * rates
    return np.array([[-c[j:].sum() for j in range(3)], [-s[j:].sum() for j in range(3)], [0.0, 0.0, 0.0]])


def circle_sample(t: float, centre=(1.45, 0.0), radius=0.25, omega=2 * np.pi, theta=None, name="ee") -> TaskSample:
    """Point on a circle (m, rad/s) with analytic velocity and acceleration; theta: fixed orientation."""
    c, s = np.cos(omega * t), np.sin(omega * t)
    position = [centre[0] + radius * c, centre[1] + radius * s, 0.0]
    velocity = [-radius * omega * s, radius * omega * c, 0.0]
    acceleration = [-radius * omega ** 2 * c, -radius * omega ** 2 * s, 0.0]
    quaternion = quaternion_from_rpy(0.0, 0.0, 0.0 if theta is None else theta)
    return TaskSample(name, position, quaternion, velocity, np.zeros(3), acceleration, np.zeros(3))
