"""PD joint control, optionally with gravity compensation from a model.

tau = K_p e + K_d e' (+ g(q)),  e = q_d - q. With K_p = K_v Lambda and K_d = K_v this is the
neuro-adaptive law with the network switched off, tau = K_v r (eq. 7.11 without W^T sigma and v):
the baseline of the acceptance test ("PD with the same K_v and Lambda").
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_control.controller import ControlError, Controller, GravityModel, per_joint


class PDController(Controller):
    """tau = K_p e + K_d e' (+ g(q)); gains per joint (N m/rad, N m s/rad)."""

    def __init__(self, joint_names: Sequence[str], torque_limits_n_m: NDArray[np.float64], kp: ArrayLike, kd: ArrayLike,
                 gravity_model: GravityModel | None = None) -> None:
        super().__init__(joint_names, torque_limits_n_m)
        self.kp = per_joint(kp, self.n_joints, "kp")
        self.kd = per_joint(kd, self.n_joints, "kd")
        if np.any(self.kp < 0) or np.any(self.kd <= 0):
            raise ControlError("PD gains: kp must be >= 0 and kd > 0", kp=self.kp.tolist(), kd=self.kd.tolist())
        self.gravity_model = gravity_model
        self.follow_gravity_contacts(gravity_model)

    @classmethod
    def from_filtered_error_gains(cls, joint_names: Sequence[str], torque_limits_n_m: NDArray[np.float64], kv: ArrayLike,
                                  lam: ArrayLike,
                                  gravity_model: GravityModel | None = None) -> PDController:
        """tau = K_v (e' + Lambda e) = K_v r: K_p = K_v Lambda, K_d = K_v."""
        n = len(joint_names)
        kv, lam = per_joint(kv, n, "kv"), per_joint(lam, n, "lambda")
        return cls(joint_names, torque_limits_n_m, kv * lam, kv, gravity_model)

    def _efforts(self, t_s: float, q: NDArray[np.float64], qdot: NDArray[np.float64], q_d: NDArray[np.float64],
                 qdot_d: NDArray[np.float64],
                 qddot_d: NDArray[np.float64]) -> NDArray[np.float64]:
        e, edot = q_d - q, qdot_d - qdot
        self._record_errors(e, edot + (self.kp / self.kd) * e)
        tau = self.kp * e + self.kd * edot
        if self.gravity_model is not None:
            tau = tau + self.gravity_model.gravity_torques(q)
        efforts: NDArray[np.float64] = tau
        return efforts
