"""The task contract: an error and a Jacobian, both in the task's base frame."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import NDArray

from nd_common.errors import NdError
from nd_common.records import TaskSample
from nd_model.robot_model import Configuration

#: Row names of a full pose task: position of the origin, then rotation (error / angular rate).
POSE_ROWS = ("x", "y", "z", "rx", "ry", "rz")


class TaskError(NdError):
    """A task is misconfigured (unknown rows, frame)."""


class Task(ABC):
    """One block of the task vector x_e (thesis eq. 2.1), expressed in ``base_frame``.

    Subclasses implement ``compute_error`` (x_d - f(q), eq. 2.6, with a proper rotation error)
    and ``compute_jacobian`` (the rows of J(q), eq. 2.2, that match the error) plus the task
    coordinates of a desired sample's rates.
    """

    def __init__(self, name: str, base_frame: str, rows: tuple[str, ...]) -> None:
        unknown = [r for r in rows if r not in POSE_ROWS]
        if unknown or not rows:
            raise TaskError("task rows must be a non-empty subset of x, y, z, rx, ry, rz", task=name, rows=rows)
        self.name = name
        self.base_frame = base_frame
        self.rows = tuple(rows)
        index = [POSE_ROWS.index(r) for r in rows]
        # consecutive rows (x y z, rx ry rz, all six): a slice, a view instead of a fancy-indexed copy
        consecutive = bool(index) and index == list(range(index[0], index[-1] + 1))
        self._row_index = slice(index[0], index[-1] + 1) if consecutive else np.array(index, dtype=int)

    @property
    def dim(self) -> int:
        return len(self.rows)

    @abstractmethod
    def compute_error(self, configuration: Configuration, target: TaskSample) -> NDArray[np.float64]:
        """Task error x_d - f(q) of the selected rows."""

    @abstractmethod
    def compute_jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        """dim x n_joints Jacobian of the selected rows."""

    @abstractmethod
    def measure(self, configuration: Configuration) -> TaskSample:
        """The task's actual pose (and twist, when the configuration has velocities)."""

    def target_rate(self, target: TaskSample) -> NDArray[np.float64]:
        """Desired task rate x_d' of the selected rows (linear velocity, angular velocity)."""
        return np.concatenate([target.linear_velocity, target.angular_velocity])[self._row_index]

    def target_rate_derivative(self, target: TaskSample) -> NDArray[np.float64]:
        """Desired task acceleration x_d'' of the selected rows."""
        return np.concatenate([target.linear_acceleration, target.angular_acceleration])[self._row_index]

    def select(self, full: NDArray[np.float64]) -> NDArray[np.float64]:
        return full[self._row_index]
