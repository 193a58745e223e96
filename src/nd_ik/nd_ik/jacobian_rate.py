"""dJ/dt of a task stack: directional difference (default), the thesis's tensor (eq. 8.4-8.5), Pinocchio.

* ``directional``: (J(q + h qdot) - J(q)) / h with h = step / |qdot|: one extra Jacobian (the
  project's one dJ/dt along a direction; the humanoid tasks use it too).
* ``tensor``: the thesis's way: dJ/dq_i by a forward difference per joint (eq. 8.5), N extra
  Jacobians, contracted with qdot (eq. 8.4). Kept as the reference the others are tested against.
* ``analytic``: Pinocchio's frame Jacobian time variation, for stacks of frame tasks whose base
  frame is fixed in the world of a fixed-base robot (the three-link arm); otherwise IkError.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_ik.errors import IkError
from nd_ik.tasks import FrameTask, TaskStack
from nd_model.robot_model import RobotModel

METHODS = ("auto", "directional", "tensor", "analytic")


def analytic_supported(robot: RobotModel, stack: TaskStack) -> bool:
    """True if ``analytic`` applies: a fixed-base robot and frame tasks in world-fixed base frames."""
    if robot.floating_base:
        return False
    return all(isinstance(t, FrameTask) and robot.model.frames[robot.frame_id(t.base_frame)].parentJoint == 0
               for t in stack.tasks)


def jacobian_tensor(robot: RobotModel, stack: TaskStack, q: NDArray[np.float64], delta: float = 1e-7,
                    jacobian: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """dJ/dq as a (dim, n_joints, n_joints) tensor, slice [:, :, i] = dJ/dq_i by eq. 8.5."""
    q = np.asarray(q, dtype=float)
    base = stack.jacobian(robot.configuration(q)) if jacobian is None else jacobian
    tensor = np.empty((*base.shape, robot.n_joints))
    for i in range(robot.n_joints):
        shifted = q.copy()
        shifted[i] += delta
        tensor[:, :, i] = (stack.jacobian(robot.configuration(shifted)) - base) / delta
    return tensor


def jacobian_rate_tensor(robot: RobotModel, stack: TaskStack, q: NDArray[np.float64], qdot: NDArray[np.float64],
                         delta: float = 1e-7, jacobian: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """dJ/dt = (dJ/dq) qdot (eq. 8.4) with the tensor of eq. 8.5."""
    rate: NDArray[np.float64] = jacobian_tensor(robot, stack, q, delta, jacobian) @ np.asarray(qdot, dtype=float)
    return rate


def jacobian_rate_analytic(robot: RobotModel, stack: TaskStack, q: NDArray[np.float64], qdot: NDArray[np.float64],
                           data: pin.Data | None = None) -> NDArray[np.float64]:
    """dJ/dt from pinocchio.computeJointJacobiansTimeVariation (frame tasks, world-fixed base frame)."""
    model = robot.model
    if robot.floating_base:
        raise IkError("analytic dJ/dt is implemented for fixed-base robots only; use 'directional'")
    data = model.createData() if data is None else data
    pin.computeJointJacobiansTimeVariation(model, data, robot.full_q(q), robot.full_v(qdot))
    pin.updateFramePlacements(model, data)
    blocks = []
    for task in stack.tasks:
        if not isinstance(task, FrameTask):
            raise IkError("analytic dJ/dt supports frame tasks only; use 'directional'", task=task.name)
        base_id = robot.frame_id(task.base_frame)
        if model.frames[base_id].parentJoint != 0:
            raise IkError("analytic dJ/dt needs a base frame fixed in the world; use 'directional'",
                          task=task.name, base_frame=task.base_frame)
        rotation_t = data.oMf[base_id].rotation.T
        rate = pin.getFrameJacobianTimeVariation(model, data, robot.frame_id(task.frame),
                                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, robot.v_index]
        blocks.append(np.vstack([rotation_t @ rate[:3], rotation_t @ rate[3:]])[task._row_index])
    return np.vstack(blocks)


def jacobian_rate_directional(robot: RobotModel, stack: TaskStack, q: NDArray[np.float64], qdot: NDArray[np.float64],
                              jacobian: NDArray[np.float64] | None = None, step: float = 1e-7,
                              data: pin.Data | None = None) -> NDArray[np.float64]:
    """dJ/dt = (dJ/dq) qdot as a forward difference along qdot: (J(q + h qdot) - J(q)) / h, h = step / |qdot|."""
    q, qdot = np.asarray(q, dtype=float), np.asarray(qdot, dtype=float)
    speed = float(np.linalg.norm(qdot))
    if speed == 0.0:
        return np.zeros((stack.dim, robot.n_joints))
    if jacobian is None:
        jacobian = stack.jacobian(robot.configuration(q, data=data))
    h = step / speed
    return (stack.jacobian(robot.configuration(q + h * qdot, data=data)) - jacobian) / h


def jacobian_rate(robot: RobotModel, stack: TaskStack, q: NDArray[np.float64], qdot: NDArray[np.float64],
                  method: str = "directional",
                  jacobian: NDArray[np.float64] | None = None, data: pin.Data | None = None) -> NDArray[np.float64]:
    """dJ/dt of ``stack`` at (q, qdot) by ``method`` (one of METHODS; ``auto``: analytic where supported,
    else directional); ``data``: scratch pinocchio.Data."""
    if method == "auto":
        method = "analytic" if analytic_supported(robot, stack) else "directional"
    if method == "directional":
        return jacobian_rate_directional(robot, stack, q, qdot, jacobian, data=data)
    if method == "tensor":
        return jacobian_rate_tensor(robot, stack, q, qdot, jacobian=jacobian)
    if method == "analytic":
        return jacobian_rate_analytic(robot, stack, q, qdot, data)
    raise IkError("unknown jacobian_rate method", method=method, known=METHODS)
