"""The measured DCM for step adjustment (ROS-free): the COM from the joints and the measured base pose,
in the support foot's level frame (its position, its yaw, gravity's vertical; nd_common.dcm), its rate
by differencing successive samples and low-passing them, and xi = c + c' / omega.

The trajectory node's tasks are in the planned support foot's frame; this is the same point measured
from the foot where it stands, so the two DCMs compare directly."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.dcm import DifferencedVelocity, divergent_component, point_in_level_frame
from nd_model.robot_model import RobotModel


class MeasuredDcm:
    """The DCM of a floating-base robot in its support foot's level frame, sample by sample."""

    def __init__(self, robot: RobotModel, omega_per_s: float, velocity_time_constant_s: float) -> None:
        self.robot = robot
        self.omega_per_s = omega_per_s
        self.tau_s = velocity_time_constant_s
        self._data = pin.Data(robot.model)
        self._rate = DifferencedVelocity()
        self._velocity: NDArray[np.float64] | None = None
        self._frame: str | None = None

    def update(self, q_joints: NDArray[np.float64], base_pose: pin.SE3, support_frame: str,
               dt_s: float) -> NDArray[np.float64]:
        """The DCM (m, 3) of this sample. On a new support foot the differencing restarts (the filtered rate carries
        on: the feet share the world's yaw)."""
        model, data = self.robot.model, self._data
        q = self.robot.full_q(q_joints, base_pose)
        com_world = pin.centerOfMass(model, data, q)  # forward kinematics too
        frame_id = self.robot.frame_id(support_frame)
        foot = pin.updateFramePlacement(model, data, frame_id)
        com = point_in_level_frame(com_world, foot.rotation, foot.translation)
        if support_frame != self._frame:
            self._frame = support_frame
            self._rate.reset()
        raw = self._rate.update(com, dt_s)
        if raw is not None:
            if self._velocity is None or self.tau_s <= 0.0:
                self._velocity = raw
            else:
                self._velocity = self._velocity + (1.0 - math.exp(-dt_s / self.tau_s)) * (raw - self._velocity)
        velocity = self._velocity if self._velocity is not None else np.zeros(3)
        return divergent_component(com, velocity, self.omega_per_s)
