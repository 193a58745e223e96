"""Joint references for the three-link arm: the circle of the chapter-5/7 scenarios through the
closed-form inverse kinematics of the square [x, y, theta] task (thesis appendix A), and a random
smooth bounded reference for robustness tests.

Positions and velocities are in the arm's base frame (x forward, y up); theta is the absolute
angle of the last link, q1 + q2 + q3. The [x, y, theta] Jacobian is singular at q2 = n pi.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_control.arm_model import THREE_LINK_LENGTHS_M


@dataclass(frozen=True)
class JointReference:
    """q_d, q_d', q_d'' at one instant (rad, rad/s, rad/s^2)."""

    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    qddot: NDArray[np.float64]


def task_jacobian(q: NDArray[np.float64], lengths_m: Sequence[float] = THREE_LINK_LENGTHS_M) -> NDArray[np.float64]:
    """3 x 3 Jacobian of [x, y, theta] (appendix A)."""
    theta = np.cumsum(q)
    a = np.asarray(lengths_m)
    ls, lc = a * np.sin(theta), a * np.cos(theta)
    # column j: sum over links k >= j
    return np.vstack([-np.cumsum(ls[::-1])[::-1], np.cumsum(lc[::-1])[::-1], np.ones(3)])


def task_bias_acceleration(q: NDArray[np.float64], qdot: NDArray[np.float64],
                           lengths_m: Sequence[float] = THREE_LINK_LENGTHS_M) -> NDArray[np.float64]:
    """J'(q, q') q': x'' = J q'' + J' q', with J' q' = -sum_k a_k theta'_k^2 (cos, sin)(theta_k)."""
    theta, theta_dot = np.cumsum(q), np.cumsum(qdot)
    a = np.asarray(lengths_m)
    w = a * theta_dot**2
    return np.array([-(w @ np.cos(theta)), -(w @ np.sin(theta)), 0.0])


def inverse_kinematics(x: float, y: float, theta: float, elbow: int = 1,
                       lengths_m: Sequence[float] = THREE_LINK_LENGTHS_M) -> NDArray[np.float64]:
    """Closed-form IK of [x, y, theta]; ``elbow`` = +1 gives q2 > 0, -1 gives q2 < 0."""
    a1, a2, a3 = lengths_m
    wx, wy = x - a3 * np.cos(theta), y - a3 * np.sin(theta)
    cos_q2 = (wx * wx + wy * wy - a1 * a1 - a2 * a2) / (2 * a1 * a2)
    if abs(cos_q2) > 1.0:
        raise ValueError(f"pose ({x:.3f}, {y:.3f}, {theta:.3f}) is out of reach")
    q2 = elbow * np.arccos(cos_q2)
    q1 = np.arctan2(wy, wx) - np.arctan2(a2 * np.sin(q2), a1 + a2 * np.cos(q2))
    return np.array([q1, q2, theta - q1 - q2])


@dataclass(frozen=True)
class CircleReference:
    """End-effector circle, theta fixed: p(t) = c + R (cos(w t + phase), sin(w t + phase)).

    Defaults: diameter 0.5 m at 2 pi rad/s (the thesis's chapter-5/7 circle), centred at
    (1.2, 0.6) m in base_link with theta = 0; q2 stays in [1.8, 2.5] rad, far from q2 = 0, pi.
    """

    center_m: tuple[float, float] = (1.2, 0.6)
    radius_m: float = 0.25
    omega_rad_s: float = 2 * np.pi
    theta_rad: float = 0.0
    phase_rad: float = 0.0
    elbow: int = 1

    def task(self, t_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        angle = self.omega_rad_s * t_s + self.phase_rad
        c, s = np.cos(angle), np.sin(angle)
        r, w = self.radius_m, self.omega_rad_s
        pose = np.array([self.center_m[0] + r * c, self.center_m[1] + r * s, self.theta_rad])
        velocity = np.array([-r * w * s, r * w * c, 0.0])
        acceleration = np.array([-r * w * w * c, -r * w * w * s, 0.0])
        return pose, velocity, acceleration

    def __call__(self, t_s: float) -> JointReference:
        pose, velocity, acceleration = self.task(t_s)
        q = inverse_kinematics(pose[0], pose[1], pose[2], elbow=self.elbow)
        jac = task_jacobian(q)
        qdot = np.asarray(np.linalg.solve(jac, velocity), dtype=float)
        qddot = np.asarray(np.linalg.solve(jac, acceleration - task_bias_acceleration(q, qdot)), dtype=float)
        return JointReference(q, qdot, qddot)


@dataclass(frozen=True)
class RandomSmoothReference:
    """q_d(t) = q0 + sum_k A_k sin(w_k t + phi_k): C-infinity and bounded, with bounded derivatives."""

    q0: NDArray[np.float64]
    amplitudes: NDArray[np.float64]
    omegas_rad_s: NDArray[np.float64]
    phases_rad: NDArray[np.float64]

    @classmethod
    def draw(cls, rng: np.random.Generator, n_joints: int, n_terms: int = 3, amplitude_rad: float = 0.4,
             max_omega_rad_s: float = 4.0, q0: ArrayLike | None = None) -> RandomSmoothReference:
        return cls(q0=np.zeros(n_joints) if q0 is None else np.asarray(q0, dtype=float),
                   amplitudes=rng.uniform(-amplitude_rad, amplitude_rad, (n_terms, n_joints)) / n_terms,
                   omegas_rad_s=rng.uniform(0.5, max_omega_rad_s, (n_terms, n_joints)),
                   phases_rad=rng.uniform(0, 2 * np.pi, (n_terms, n_joints)))

    def __call__(self, t_s: float) -> JointReference:
        angle = self.omegas_rad_s * t_s + self.phases_rad
        s, c = np.sin(angle), np.cos(angle)
        a, w = self.amplitudes, self.omegas_rad_s
        return JointReference(self.q0 + (a * s).sum(0), (a * w * c).sum(0), -(a * w * w * s).sum(0))
