"""Computed-torque control with a (possibly wrong) rigid-body model.

tau = M(q) (q_d'' + K_d e' + K_p e) + C(q, q') q' + g(q)   (feedback linearisation; e = q_d - q)

With an exact model the closed loop is e'' + K_d e' + K_p e = 0 per joint: the floor of the
comparison. The model-uncertainty scenario gives this controller the nominal URDF while the
simulated arm differs (:func:`nd_model.perturbation.write_perturbed_urdf`).

A humanoid on its feet: with an ``inverse_dynamics`` model (nd_control.contact_dynamics) the torque is
that model's tau(q, q', a) for a = q_d'' + K_d e' + K_p e, the support foot holding the body.

Feedback in torque instead (``torque_gains``: K_p in N m/rad, K_d in N m s/rad, a PD's gains):

tau = ID(q, q', q_d'') + K_p e + K_d e'   (PD with the model's inverse dynamics as feedforward)

The model then predicts the reference motion's torque and the PD corrects the rest with a stiffness
that does not scale with the model's inertia (a swing foot's ankle: 0.01 kg m^2).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_control.controller import ControlError, Controller, DynamicsModel, GravityModel, InverseDynamicsModel, per_joint


class ComputedTorqueController(Controller):
    """Feedback linearisation; K_p (1/s^2) and K_d (1/s) per joint (or a PD with the model's feedforward)."""

    def __init__(self, joint_names: Sequence[str], torque_limits_n_m: NDArray[np.float64], model: DynamicsModel,
                 kp: ArrayLike, kd: ArrayLike, gravity_model: GravityModel | None = None,
                 inverse_dynamics: InverseDynamicsModel | None = None,
                 torque_gains: tuple[ArrayLike, ArrayLike] | None = None) -> None:
        """``gravity_model``: a humanoid on its feet replaces the model's fixed-base g(q) by this one (e.g. the
        contact-phase load-shared gravity): tau = M a + (C q' + g) - g + g_contact. ``inverse_dynamics``:
        tau = inverse_dynamics.torques(q, q', a) instead of the joint-space model (its contact phases fed
        through ``gravity_model``, which must then be the contact-phase gravity it shares them with)."""
        super().__init__(joint_names, torque_limits_n_m)
        self.kp = per_joint(kp, self.n_joints, "kp")
        self.kd = per_joint(kd, self.n_joints, "kd")
        if np.any(self.kp < 0) or np.any(self.kd <= 0):
            raise ControlError("computed-torque gains: kp must be >= 0 and kd > 0",
                               kp=self.kp.tolist(), kd=self.kd.tolist())
        self.torque_gains: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        if torque_gains is not None:
            torque_kp, torque_kd = (per_joint(g, self.n_joints, name) for g, name in zip(torque_gains, ("kp", "kd"),
                                                                                           strict=True))
            if np.any(torque_kp < 0) or np.any(torque_kd <= 0):
                raise ControlError("torque feedback gains: kp must be >= 0 and kd > 0",
                                   kp=torque_kp.tolist(), kd=torque_kd.tolist())
            self.torque_gains = (torque_kp, torque_kd)
        self.model = model
        self.gravity_model = gravity_model
        self.inverse_dynamics = inverse_dynamics
        self.follow_gravity_contacts(gravity_model)

    def _efforts(self, t_s: float, q: NDArray[np.float64], qdot: NDArray[np.float64], q_d: NDArray[np.float64],
                 qdot_d: NDArray[np.float64],
                 qddot_d: NDArray[np.float64]) -> NDArray[np.float64]:
        e, edot = q_d - q, qdot_d - qdot
        if self.torque_gains is not None:
            torque_kp, torque_kd = self.torque_gains
            self._record_errors(e, edot + (torque_kp / torque_kd) * e)
            return self._inverse_dynamics(q, qdot, qddot_d) + torque_kp * e + torque_kd * edot
        self._record_errors(e, edot + (self.kp / self.kd) * e)
        return self._inverse_dynamics(q, qdot, qddot_d + self.kd * edot + self.kp * e)

    def _inverse_dynamics(self, q: NDArray[np.float64], qdot: NDArray[np.float64],
                          acceleration: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.inverse_dynamics is not None:
            return self.inverse_dynamics.torques(q, qdot, acceleration)
        tau = self.model.mass_matrix(q) @ acceleration + self.model.bias_forces(q, qdot)
        if self.gravity_model is not None:
            tau = tau - self.model.gravity_torques(q) + self.gravity_model.gravity_torques(q)
        return tau
