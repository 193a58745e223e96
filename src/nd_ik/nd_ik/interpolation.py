"""Desired task state between two reference samples (the IK integrates between stamps).

Positions and linear velocities: cubic Hermite of (x_d, xdot_d) at both ends. Orientations: the
same cubic Hermite on the rotation vector phi of R(s) = exp(phi(s)) R_0 (base axes) with
phi(0) = 0, phi(T) = log(R_1 R_0^T), phi'(0) = w_0, phi'(T) = w_1; its derivative is taken as the
angular velocity (exact for a fixed rotation axis, e.g. the planar arm). Accelerations: linear
interpolation of the two samples' accelerations (the cubic's second derivative is only piecewise
linear in s and less accurate than the reference's own accelerations).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_common.rotations import matrix_from_quaternion, quaternion_from_matrix
from nd_ik.errors import IkError


def hermite_basis(tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cubic Hermite weights of (p0, T v0, p1, T v1) and their d/dtau at tau in [0, 1]."""
    t2, t3 = tau * tau, tau * tau * tau
    value = np.array([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + tau, -2 * t3 + 3 * t2, t3 - t2])
    slope = np.array([6 * t2 - 6 * tau, 3 * t2 - 4 * tau + 1, -6 * t2 + 6 * tau, 3 * t2 - 2 * tau])
    return value, slope


def _blend(weights: NDArray[np.float64], parts: tuple[NDArray[np.float64], ...]) -> NDArray[np.float64]:
    """sum_k weights[k] parts[k] (summed in order, from 0)."""
    return np.asarray(sum(w * v for w, v in zip(weights, parts, strict=True)), dtype=float)


class HermiteSegment:
    """Task samples between ``previous`` (s = 0) and ``current`` (s = duration_s)."""

    def __init__(self, previous: Mapping[str, TaskSample], current: Mapping[str, TaskSample], duration_s: float) -> None:
        missing = sorted(set(current) - set(previous))
        if missing:
            raise IkError("previous reference lacks tasks of the current one", missing=missing)
        if not duration_s > 0.0:
            raise IkError("segment duration must be > 0", duration_s=duration_s)
        self.previous = previous
        self.current = current
        self.duration_s = float(duration_s)
        self._rotation0 = {n: matrix_from_quaternion(previous[n].quaternion_xyzw) for n in current}
        self._phi1 = {n: pin.log3(matrix_from_quaternion(current[n].quaternion_xyzw) @ self._rotation0[n].T) for n in current}
        self._memo: dict[float, dict[str, TaskSample]] = {}

    def sample(self, s: float) -> dict[str, TaskSample]:
        """Interpolated targets at time s after the previous stamp (memoised: RK4 asks twice for dt/2)."""
        memo = self._memo.get(s)
        if memo is None:
            memo = self._memo[s] = self._sample(s)
        return memo

    def _sample(self, s: float) -> dict[str, TaskSample]:
        if s >= self.duration_s:
            return dict(self.current)
        if s <= 0.0:
            return dict(self.previous)
        duration = self.duration_s
        tau = s / duration
        weights, slopes = hermite_basis(tau)
        out = {}
        for name, end in self.current.items():
            start = self.previous[name]
            parts_p = (start.position, duration * start.linear_velocity, end.position, duration * end.linear_velocity)
            parts_r = (np.zeros(3), duration * start.angular_velocity, self._phi1[name], duration * end.angular_velocity)
            position = _blend(weights, parts_p)
            velocity = _blend(slopes, parts_p) / duration
            phi = _blend(weights, parts_r)
            omega = _blend(slopes, parts_r) / duration
            rotation = pin.exp3(phi) @ self._rotation0[name]
            out[name] = TaskSample(
                name, position, quaternion_from_matrix(rotation), velocity, omega,
                (1.0 - tau) * start.linear_acceleration + tau * end.linear_acceleration,
                (1.0 - tau) * start.angular_acceleration + tau * end.angular_acceleration)
        return out
