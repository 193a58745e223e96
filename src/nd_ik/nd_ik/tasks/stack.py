"""The task vector: tasks stacked in order (thesis eq. 8.2)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_ik.tasks.base import Task, TaskError
from nd_model.robot_model import Configuration


class TaskStack:
    """Stacks the errors, Jacobians and desired rates of several tasks."""

    def __init__(self, tasks: Sequence[Task]) -> None:
        names = [t.name for t in tasks]
        if len(set(names)) != len(names):
            raise TaskError("task names must be unique", names=names)
        self.tasks = tuple(tasks)
        self.dim = sum(t.dim for t in tasks)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tasks)

    def _targets(self, targets: Mapping[str, TaskSample]) -> list[TaskSample]:
        missing = [t.name for t in self.tasks if t.name not in targets]
        if missing:
            raise TaskError("reference lacks tasks", missing=missing, got=sorted(targets))
        return [targets[t.name] for t in self.tasks]

    def error(self, configuration: Configuration, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        samples = self._targets(targets)
        return np.concatenate([t.compute_error(configuration, s) for t, s in zip(self.tasks, samples, strict=True)])

    def jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        return np.vstack([t.compute_jacobian(configuration) for t in self.tasks])

    def target_rate(self, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        return np.concatenate([t.target_rate(s) for t, s in zip(self.tasks, self._targets(targets), strict=False)])

    def target_rate_derivative(self, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        return np.concatenate([t.target_rate_derivative(s) for t, s in zip(self.tasks, self._targets(targets), strict=False)])

    def measure(self, configuration: Configuration) -> dict[str, TaskSample]:
        return {t.name: t.measure(configuration) for t in self.tasks}
