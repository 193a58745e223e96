"""Task coordinates to poses: exact angular velocity and acceleration from roll-pitch-yaw rates."""

import numpy as np
import pinocchio as pin

from nd_common.rotations import matrix_from_quaternion, rpy_from_quaternion
from nd_trajectory.task_pose import pose_sample


def rpy_path(t):
    return np.array([0.3 * np.sin(t), 0.2 * np.cos(2 * t), 1.0 + 0.5 * t])


def test_positions_and_yaw_map_directly():
    sample = pose_sample("ee", ("x", "y", "yaw"), np.array([1.0, 2.0, 0.5]), np.array([0.1, 0.2, 3.0]),
                         np.array([0.0, -1.0, 4.0]))
    assert np.allclose(sample.position, [1.0, 2.0, 0.0]) and np.allclose(sample.linear_velocity, [0.1, 0.2, 0.0])
    assert np.allclose(rpy_from_quaternion(sample.quaternion_xyzw), [0.0, 0.0, 0.5])
    assert np.allclose(sample.angular_velocity, [0.0, 0.0, 3.0])
    assert np.allclose(sample.angular_acceleration, [0.0, 0.0, 4.0])


def test_angular_velocity_and_acceleration_match_finite_differences():
    t, h = 0.7, 1e-5

    def sample_at(time):
        rpy = rpy_path(time)
        rate = (rpy_path(time + h) - rpy_path(time - h)) / (2 * h)
        acc = (rpy_path(time + h) - 2 * rpy + rpy_path(time - h)) / h**2
        return pose_sample("torso", ("roll", "pitch", "yaw"), rpy, rate, acc)

    s0 = sample_at(t)
    r_minus = matrix_from_quaternion(sample_at(t - h).quaternion_xyzw)
    r_plus = matrix_from_quaternion(sample_at(t + h).quaternion_xyzw)
    omega_fd = pin.log3(r_plus @ r_minus.T) / (2 * h)  # world-axes angular velocity
    assert np.allclose(s0.angular_velocity, omega_fd, atol=1e-5)
    alpha_fd = (sample_at(t + h).angular_velocity - sample_at(t - h).angular_velocity) / (2 * h)
    assert np.allclose(s0.angular_acceleration, alpha_fd, atol=1e-3)
