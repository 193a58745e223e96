"""Task coordinates -> a pose sample (ROS-free): how a curve's components become a task's pose.

A task's ``coordinates`` name its curve components among x, y, z (position, m) and roll, pitch,
yaw (rad, R = Rz(yaw) Ry(pitch) Rx(roll)); unnamed ones are zero. Rates and accelerations map
exactly: the angular velocity is w = E(rpy) rpy' and its derivative w' = E rpy'' + E' rpy'.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy

COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")


def rpy_rate_matrix(rpy: NDArray[np.float64]) -> NDArray[np.float64]:
    """E(rpy): angular velocity (base axes) = E @ (roll', pitch', yaw') for R = Rz Ry Rx."""
    _, pitch, yaw = rpy
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def rpy_rate_matrix_derivative(rpy: NDArray[np.float64], rpy_rate: NDArray[np.float64]) -> NDArray[np.float64]:
    """dE/dt along the rpy rates."""
    _, pitch, yaw = rpy
    _, pitch_rate, yaw_rate = rpy_rate
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    first = np.array([-sy * cp * yaw_rate - cy * sp * pitch_rate, cy * cp * yaw_rate - sy * sp * pitch_rate,
                      -cp * pitch_rate])
    second = np.array([-cy * yaw_rate, -sy * yaw_rate, 0.0])
    return np.column_stack([first, second, np.zeros(3)])


def pose_sample(name: str, coordinates: Sequence[str], value: NDArray[np.float64], rate: NDArray[np.float64],
                acceleration: NDArray[np.float64]) -> TaskSample:
    full = {k: np.zeros(6) for k in ("value", "rate", "acceleration")}
    for i, coordinate in enumerate(coordinates):
        j = COORDINATES.index(coordinate)
        full["value"][j] = np.atleast_1d(value)[i]
        full["rate"][j] = np.atleast_1d(rate)[i]
        full["acceleration"][j] = np.atleast_1d(acceleration)[i]
    rpy, rpy_rate, rpy_acc = full["value"][3:], full["rate"][3:], full["acceleration"][3:]
    matrix = rpy_rate_matrix(rpy)
    return TaskSample(
        name, full["value"][:3], quaternion_from_rpy(*rpy), full["rate"][:3], matrix @ rpy_rate,
        full["acceleration"][:3], matrix @ rpy_acc + rpy_rate_matrix_derivative(rpy, rpy_rate) @ rpy_rate)
