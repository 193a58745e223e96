"""Small rotation helpers (numpy only): quaternions are (x, y, z, w), as in geometry_msgs."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Quaternion of R = Rz(yaw) Ry(pitch) Rx(roll) (ROS fixed-axis roll-pitch-yaw)."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def matrix_from_quaternion(q_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    x, y, z, w = np.asarray(q_xyzw, dtype=float) / np.linalg.norm(q_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_from_matrix(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    m = np.asarray(rotation, dtype=float)
    trace = np.trace(m)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q_xyzw = np.array(q)
    return q_xyzw if q_xyzw[3] >= 0 else -q_xyzw


def rpy_from_matrix(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """Roll, pitch, yaw (rad) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    m = np.asarray(rotation, dtype=float)
    pitch = np.arcsin(np.clip(-m[2, 0], -1.0, 1.0))
    roll = np.arctan2(m[2, 1], m[2, 2])
    yaw = np.arctan2(m[1, 0], m[0, 0])
    return np.array([roll, pitch, yaw])


def rpy_from_quaternion(q_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    return rpy_from_matrix(matrix_from_quaternion(q_xyzw))


def wrap_angle(angle: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
    """Angle(s) wrapped to [-pi, pi)."""
    wrapped: float | NDArray[np.float64] = (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi
    return wrapped
