"""Pose of a robot frame relative to a base frame (end effector, torso, swing foot, hand)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_common.rotations import matrix_from_quaternion, quaternion_from_matrix
from nd_ik.tasks.base import Task
from nd_model.robot_model import Configuration


class FrameTask(Task):
    """Selected rows of the pose of ``frame`` in ``base_frame``.

    Position rows use p_d - p; rotation rows use the rotation error log(R_d R^T) in base axes,
    exact near +-pi (for a planar arm its z row is the wrapped angle difference theta_d - theta);
    the matching Jacobian rows are the frame's angular velocity in base axes.
    """

    def __init__(self, name: str, frame: str, base_frame: str, rows: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")) -> None:
        super().__init__(name, base_frame, rows)
        self.frame = frame
        self._has_rotation_rows = any(r.startswith("r") for r in rows)

    def compute_error(self, configuration: Configuration, target: TaskSample) -> NDArray[np.float64]:
        pose = configuration.relative_pose(self.frame, self.base_frame)
        position_error = target.position - pose.translation
        if not self._has_rotation_rows:
            return self.select(np.concatenate([position_error, np.zeros(3)]))
        rotation_error = pin.log3(matrix_from_quaternion(target.quaternion_xyzw) @ pose.rotation.T)
        return self.select(np.concatenate([position_error, rotation_error]))

    def compute_jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        return configuration.relative_frame_jacobian(self.frame, self.base_frame)[self._row_index]

    def measure(self, configuration: Configuration) -> TaskSample:
        pose = configuration.relative_pose(self.frame, self.base_frame)
        sample = TaskSample(self.name, pose.translation.copy(), quaternion_from_matrix(pose.rotation))
        if configuration.v_joints is not None:
            twist = configuration.relative_frame_jacobian(self.frame, self.base_frame) @ configuration.v_joints
            sample.linear_velocity, sample.angular_velocity = twist[:3], twist[3:]
        return sample
