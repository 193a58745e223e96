"""The linear inverted pendulum's divergent component of motion and the measured COM it needs
(ROS-free): shared by the IK's balance feedback (nd_ik.balance) and the trajectory node's step
adjustment (nd_trajectory.step_adjustment).

A COM at height z_c over the ground: omega = sqrt(g / z_c), xi = c + c' / omega, xi' = omega (xi - p)
(p: the ZMP; Takenaka 2009, Englsberger 2015). xi is also the instantaneous capture point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

GRAVITY_M_S2 = 9.81


def pendulum_omega(com_height_m: float) -> float:
    """The pendulum's natural frequency sqrt(g / z_c) (1/s)."""
    return math.sqrt(GRAVITY_M_S2 / com_height_m)


def divergent_component(position: NDArray[np.float64], velocity: NDArray[np.float64],
                        omega_per_s: float) -> NDArray[np.float64]:
    """xi = c + c' / omega (the DCM, also the instantaneous capture point)."""
    result: NDArray[np.float64] = np.asarray(position, dtype=float) + np.asarray(velocity, dtype=float) / omega_per_s
    return result


def yaw_rotation(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rotation about the world's vertical with the heading (x axis) of ``rotation``."""
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def point_in_level_frame(point_world: NDArray[np.float64], frame_rotation: NDArray[np.float64],
                         frame_origin: NDArray[np.float64]) -> NDArray[np.float64]:
    """A world point in the frame at ``frame_origin`` with the yaw of ``frame_rotation`` and a vertical z."""
    point: NDArray[np.float64] = yaw_rotation(frame_rotation).T @ (np.asarray(point_world, dtype=float) - frame_origin)
    return point


@dataclass
class DifferencedVelocity:
    """The rate of a measured point from its successive samples (backward difference; none across a reset)."""

    previous: NDArray[np.float64] | None = None

    def update(self, position: NDArray[np.float64], dt_s: float) -> NDArray[np.float64] | None:
        """The rate since the previous sample, None for the first one after a reset."""
        velocity = None if self.previous is None or dt_s <= 0.0 else (position - self.previous) / dt_s
        self.previous = np.array(position, dtype=float)
        return velocity

    def reset(self) -> None:
        self.previous = None
