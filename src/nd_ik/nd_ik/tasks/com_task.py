"""Centre of mass of the whole robot in a base frame (the support foot)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_ik.tasks.base import Task
from nd_model.robot_model import Configuration


class ComTask(Task):
    """Selected coordinates (x, y, z) of the COM in ``base_frame``."""

    def __init__(self, name: str, base_frame: str, rows: tuple[str, ...] = ("x", "y", "z")) -> None:
        super().__init__(name, base_frame, rows)
        if any(r.startswith("r") for r in rows):
            raise ValueError("a COM task has only x, y, z rows")

    def compute_error(self, configuration: Configuration, target: TaskSample) -> NDArray[np.float64]:
        com = configuration.point_in_base(configuration.com(), self.base_frame)
        return self.select(np.concatenate([target.position - com, np.zeros(3)]))

    def compute_jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        linear = configuration.relative_point_jacobian(configuration.com(), configuration.com_jacobian(), self.base_frame)
        return np.vstack([linear, np.zeros_like(linear)])[self._row_index]

    def measure(self, configuration: Configuration) -> TaskSample:
        sample = TaskSample(self.name, configuration.point_in_base(configuration.com(), self.base_frame))
        if configuration.v_joints is not None:
            jac = configuration.relative_point_jacobian(configuration.com(), configuration.com_jacobian(), self.base_frame)
            sample.linear_velocity = jac @ configuration.v_joints
        return sample
