"""Safe start and joint limits of the published joint reference (no ROS).

Approach: a reference that does not start at the robot's pose would make the arm jump to it. The
IK node instead moves from the measured start q0 to the first IK solution q1 along a quintic
(minimum-jerk) joint path, then starts the experiment there:

    q(t) = q0 + (q1 - q0) s(tau),  s = 10 tau^3 - 15 tau^4 + 6 tau^5,  tau = (t - t0) / T
    peak |qdot_j| = 15/8 |dq_j| / T,   peak |qddot_j| = 10/sqrt(3) |dq_j| / T^2

T is the shortest duration that keeps every joint within its velocity and acceleration limits
(``approach_duration``). q1 comes from a damped Newton IK of the first task reference, seeded at q0
(``solve_start``).

Limiter: every published joint reference passes a per-joint velocity / acceleration limiter
(``JointLimiter``). A sample within the limits, whose step from the previous one is within them
too, passes through unchanged (bit for bit); otherwise the limiter takes over and moves towards the
reference with bounded velocity and acceleration until it has caught up, and counts the samples.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_common.records import TaskSample
from nd_ik.errors import IkError
from nd_ik.inverses import damped_gram
from nd_ik.tasks import TaskStack
from nd_model.robot_model import RobotModel

PEAK_VELOCITY = 15.0 / 8.0  # quintic: max s'(tau)
PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)  # quintic: max |s''(tau)|
FALLBACK_VELOCITY_LIMIT_RAD_S = 1.0  # joints whose URDF gives no velocity limit


def joint_velocity_limits(robot: RobotModel) -> NDArray[np.float64]:
    """The URDF velocity limits (rad/s); joints without one get FALLBACK_VELOCITY_LIMIT_RAD_S."""
    limit = np.asarray(robot.velocity_limit, dtype=float).copy()
    limit[~np.isfinite(limit) | (limit <= 0.0)] = FALLBACK_VELOCITY_LIMIT_RAD_S
    return limit


def per_joint(values: ArrayLike, n_joints: int, name: str) -> NDArray[np.float64]:
    """One value for every joint, or one per joint, as a vector of n_joints (> 0)."""
    array = np.asarray(values, dtype=float).reshape(-1)
    if array.size == 1:
        array = np.full(n_joints, array[0])
    if array.shape != (n_joints,) or not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise IkError(f"{name} needs one positive value or one per joint", got=array.tolist(), joints=n_joints)
    return array


def approach_duration(dq: NDArray[np.float64], velocity_limit: NDArray[np.float64],
                      acceleration_limit: NDArray[np.float64]) -> float:
    """The shortest T of the quintic path over dq within the velocity and acceleration limits."""
    dq = np.abs(np.asarray(dq, dtype=float))
    by_velocity = PEAK_VELOCITY * dq / velocity_limit
    by_acceleration = np.sqrt(PEAK_ACCELERATION * dq / acceleration_limit)
    return float(np.max(np.maximum(by_velocity, by_acceleration), initial=0.0))


@dataclass(frozen=True)
class Approach:
    """The quintic joint path from q0 at t0_s to q1 at t0_s + duration_s."""

    q0: NDArray[np.float64]
    q1: NDArray[np.float64]
    t0_s: float
    duration_s: float

    @property
    def end_s(self) -> float:
        return self.t0_s + self.duration_s

    def sample(self, t_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(q, qdot, qddot) at t_s (held at q0 before t0_s and at q1 after the end)."""
        dq = self.q1 - self.q0
        if self.duration_s <= 0.0:
            return self.q1.copy(), np.zeros_like(dq), np.zeros_like(dq)
        tau = min(max((t_s - self.t0_s) / self.duration_s, 0.0), 1.0)
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        s1 = 30.0 * tau**2 * (1.0 - tau) ** 2 / self.duration_s
        s2 = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / self.duration_s**2
        return self.q0 + s * dq, s1 * dq, s2 * dq


def plan_approach(q0: NDArray[np.float64], q1: NDArray[np.float64], t0_s: float, velocity_limit: NDArray[np.float64],
                  acceleration_limit: NDArray[np.float64], quantum_s: float = 1e-3) -> Approach:
    """The quickest quintic approach within the limits, its duration rounded up to ``quantum_s``."""
    duration = approach_duration(np.asarray(q1) - np.asarray(q0), velocity_limit, acceleration_limit)
    duration = math.ceil(duration / quantum_s - 1e-9) * quantum_s
    return Approach(np.asarray(q0, dtype=float).copy(), np.asarray(q1, dtype=float).copy(), float(t0_s), duration)


@dataclass(frozen=True)
class StartSolution:
    q: NDArray[np.float64]
    task_error: float  # ||x_d - f(q)|| at the solution
    iterations: int
    converged: bool


def solve_start(robot: RobotModel, stack: TaskStack, q_seed: NDArray[np.float64], targets: Mapping[str, TaskSample],
                tolerance: float = 1e-9, max_iterations: int = 200, damping: float = 1e-3) -> StartSolution:
    """Damped Newton IK of the task targets from q_seed (q += J^T (J J^T + lambda^2 I)^-1 e, eq. 6.8),
    kept within the URDF joint limits; the closest reachable point when the target is out of reach."""
    q = np.asarray(q_seed, dtype=float).copy()
    data = robot.model.createData()
    error = np.zeros(stack.dim)
    for iteration in range(max_iterations + 1):
        configuration = robot.configuration(q, data=data)
        error = stack.error(configuration, targets)
        if float(np.linalg.norm(error)) < tolerance:
            return StartSolution(q, float(np.linalg.norm(error)), iteration, True)
        if iteration == max_iterations:
            break
        jacobian = stack.jacobian(configuration)
        q = np.clip(q + jacobian.T @ np.linalg.solve(damped_gram(jacobian, damping), error), robot.lower, robot.upper)
    return StartSolution(q, float(np.linalg.norm(error)), max_iterations, False)


class JointLimiter:
    """Velocity / acceleration limiter on a stream of joint references (q, qdot, qddot).

    Pass-through while the reference keeps within the limits (the output is the input, object for
    object; with ``enforce`` false always: samples outside the limits are only counted). Otherwise
    tracking: qdot_out follows qdot_ref plus a correction towards q_ref (e / catch_up_s, at most the
    braking speed sqrt(2 a |e|)), clipped to the acceleration and velocity limits; back to pass-through once within
    ``rejoin_rad`` and ``rejoin_rad_s`` of the reference.
    """

    def __init__(self, velocity_limit: NDArray[np.float64], acceleration_limit: NDArray[np.float64], enforce: bool = True,
                 catch_up_s: float = 0.02, rejoin_rad: float = 1e-6, rejoin_rad_s: float = 1e-4) -> None:
        self.velocity_limit = np.asarray(velocity_limit, dtype=float)
        self.acceleration_limit = np.asarray(acceleration_limit, dtype=float)
        if self.velocity_limit.shape != self.acceleration_limit.shape or np.any(self.velocity_limit <= 0.0) \
                or np.any(self.acceleration_limit <= 0.0):
            raise IkError("limiter: positive velocity and acceleration limits, one per joint",
                          velocity=self.velocity_limit.tolist(), acceleration=self.acceleration_limit.tolist())
        self.enforce = enforce
        self.catch_up_s = catch_up_s
        self.rejoin_rad = rejoin_rad
        self.rejoin_rad_s = rejoin_rad_s
        self.q: NDArray[np.float64] | None = None
        self.qdot: NDArray[np.float64] | None = None
        self.tracking = False
        self.limited_samples = 0  # samples the limiter changed
        self.over_limit_samples = 0  # samples of the incoming reference outside the limits
        self.samples = 0
        self.peak_velocity_ratio = 0.0  # max |qdot_out| / limit over the published samples
        self.peak_reference_velocity_ratio = 0.0  # the same of the incoming reference

    def reset(self, q: NDArray[np.float64], qdot: NDArray[np.float64]) -> None:
        """Continue from (q, qdot) (e.g. the end of the approach) without counting a sample."""
        self.q, self.qdot = np.asarray(q, dtype=float).copy(), np.asarray(qdot, dtype=float).copy()
        self.tracking = False

    def _within(self, q: NDArray[np.float64], qdot: NDArray[np.float64], qddot: NDArray[np.float64], dt_s: float) -> bool:
        v, a = self.velocity_limit, self.acceleration_limit
        if np.any(np.abs(qdot) > v) or np.any(np.abs(qddot) > a):
            return False
        if self.q is None or self.qdot is None or dt_s <= 0.0:
            return True
        slack = 1e-9
        return bool(np.all(np.abs(q - self.q) <= v * dt_s * (1 + slack) + 1e-12)
                    and np.all(np.abs(qdot - self.qdot) <= a * dt_s * (1 + slack) + 1e-12))

    def limit(self, q: NDArray[np.float64], qdot: NDArray[np.float64], qddot: NDArray[np.float64],
              dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], bool]:
        """The published (q, qdot, qddot) for this reference sample, dt_s after the previous one;
        the flag says whether the limiter changed it."""
        self.samples += 1
        self.peak_reference_velocity_ratio = max(self.peak_reference_velocity_ratio,
                                                 float(np.max(np.abs(qdot) / self.velocity_limit, initial=0.0)))
        within = self._within(q, qdot, qddot, dt_s)
        if not within:
            self.over_limit_samples += 1
        if not self.enforce or (not self.tracking and within):
            self.q, self.qdot = q, qdot
            self.peak_velocity_ratio = max(self.peak_velocity_ratio,
                                           float(np.max(np.abs(qdot) / self.velocity_limit, initial=0.0)))
            return q, qdot, qddot, False
        if self.q is None or self.qdot is None or dt_s <= 0.0:  # no history: hold the sample's position, clip its rates
            self.q, self.qdot = q, np.clip(qdot, -self.velocity_limit, self.velocity_limit)
            self.tracking = True
            self.limited_samples += 1
            return q, self.qdot, np.clip(qddot, -self.acceleration_limit, self.acceleration_limit), True
        self.tracking = True
        self.limited_samples += 1
        v, a = self.velocity_limit, self.acceleration_limit
        error = q - (self.q + 0.5 * (self.qdot + qdot) * dt_s)  # the lag if the reference's rate were followed
        # towards the reference: e / catch_up_s near it, and never faster than braking at a allows
        correction = np.sign(error) * np.minimum(np.sqrt(2.0 * a * np.abs(error)),
                                                 np.abs(error) / max(self.catch_up_s, dt_s))
        wanted = np.clip(qdot + correction, -v, v)
        qdot_out = np.clip(wanted, self.qdot - a * dt_s, self.qdot + a * dt_s)
        qdot_out = np.clip(qdot_out, -v, v)
        q_out = self.q + 0.5 * (self.qdot + qdot_out) * dt_s
        qddot_out = (qdot_out - self.qdot) / dt_s
        self.q, self.qdot = q_out, qdot_out
        self.peak_velocity_ratio = max(self.peak_velocity_ratio, float(np.max(np.abs(qdot_out) / v, initial=0.0)))
        if np.all(np.abs(q - q_out) <= self.rejoin_rad) and np.all(np.abs(qdot - qdot_out) <= self.rejoin_rad_s):
            self.tracking = False
        return q_out, qdot_out, qddot_out, True

    def statistics(self) -> dict[str, float | int]:
        return {"enforced": self.enforce, "samples": self.samples, "limited_samples": self.limited_samples,
                "over_limit_samples": self.over_limit_samples,
                "peak_velocity_over_limit": self.peak_velocity_ratio,
                "peak_reference_velocity_over_limit": self.peak_reference_velocity_ratio}
