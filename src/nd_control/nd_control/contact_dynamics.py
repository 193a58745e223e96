"""Contact-consistent inverse dynamics of a humanoid on its feet: computed torque with the stance
foot holding the body, not the robot in the air.

Floating-base dynamics (Pinocchio's model; nu = (v_base, q'), LOCAL base velocity):

    M nu' + h(q, nu) = S^T tau + sum_i J_i^T f_i                       (the floating-base equations)

The support foot (the one the load sharing takes as flat; ``nd_control.load_sharing``) does not
move: J_s nu = 0 and J_s nu' + Jdot_s nu = 0. Given the joints' rates q' and the desired joint
accelerations q'' (computed torque's q_d'' + K_d e' + K_p e), those two 6-row constraints give the
base's velocity and acceleration:

    v_base  = -J_s,base^-1 J_s,joints q'                                (support foot still)
    a_base  = -J_s,base^-1 (J_s,joints q'' + Jdot_s nu)                 (support foot not accelerating)

Then b = M nu' + h = RNEA(q, nu, nu'). Its six base rows are carried by the feet in contact,
b_base = sum_i J_i,base^T f_i, with the wrenches of least weighted norm (the same distribution as the
load-shared gravity, with its contact set and load weights), and the joints take the rest:

    tau = b_joints - sum_i J_i,joints^T f_i

With nu = nu' = 0 this is the load-shared gravity exactly. While a harness holds the pelvis (support
fraction s < 1) the result blends towards the fixed-base inverse dynamics (base still, no contact
forces): tau = s tau_contact + (1 - s) tau_fixed.

The base orientation is the load sharing's: the support sole level, so joint states alone suffice.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_control.load_sharing import ContactRampedGravity, LoadSharedGravity

LOCAL = pin.ReferenceFrame.LOCAL


class ContactConsistentDynamics:
    """tau(q, q', q'') in the load sharing's joint order, the support foot fixed (module docstring).

    ``contacts``: the contact-phase load sharing (its feet, load weights, support foot and support
    fraction follow /nd_sim/contacts through ``update_contacts``)."""

    def __init__(self, contacts: ContactRampedGravity) -> None:
        self.contacts = contacts
        self.shared: LoadSharedGravity = contacts.gravity
        self.joint_names = self.shared.joint_names
        robot = self._robot = self.shared.robot
        self._model = robot.model
        self._data = robot.model.createData()
        self._v_index = robot.v_index
        self._to_model = self.shared.model_order
        self.last_base_acceleration = np.zeros(6)
        self.last_wrenches: dict[str, NDArray[np.float64]] = {}

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool]) -> None:
        """Feed the contact phases (the load sharing's ramps, support foot, harness release)."""
        self.contacts.update_contacts(t_s, in_contact)

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The static part (at rest): the contact-phase load-shared gravity."""
        return self.contacts.gravity_torques(q)

    def torques(self, q: NDArray[np.float64], qdot: NDArray[np.float64],
                joint_acceleration: NDArray[np.float64]) -> NDArray[np.float64]:
        """Joint torques (N m, ``joint_names`` order) that give ``joint_acceleration`` (rad/s^2) at
        (q, q') with the support foot fixed and the base's load carried by the feet in contact."""
        shared, model, data = self.shared, self._model, self._data
        fraction = self.contacts.support_fraction
        full_q = shared.full_configuration(q)
        velocity = self._robot.full_v(np.asarray(qdot, dtype=float)[self._to_model])
        acceleration = self._robot.full_v(np.asarray(joint_acceleration, dtype=float)[self._to_model])
        tau_model = np.zeros(model.nv)
        if fraction > 0.0:
            pin.computeJointJacobians(model, data, full_q)
            pin.updateFramePlacements(model, data)
            support_id = shared.sole_id(shared.config.reference_foot)
            support = pin.getFrameJacobian(model, data, support_id, LOCAL)
            base_block = support[:, :6]
            velocity[:6] = np.linalg.solve(base_block, -support[:, 6:] @ velocity[6:])  # support foot still
            pin.forwardKinematics(model, data, full_q, velocity, np.zeros(model.nv))
            drift = pin.getFrameAcceleration(model, data, support_id, LOCAL).vector  # Jdot_s nu
            acceleration[:6] = np.linalg.solve(base_block, -(support[:, 6:] @ acceleration[6:] + drift))
            generalized = pin.rnea(model, data, full_q, velocity, acceleration)  # M nu' + h
            jacobians = np.vstack([pin.getFrameJacobian(model, data, shared.sole_id(side), LOCAL)
                                   for side in shared.contacts])
            wrench = shared.distribute(jacobians[:, :6], generalized[:6])
            self.last_wrenches = {side: wrench[6 * k:6 * k + 6] for k, side in enumerate(shared.contacts)}
            self.last_base_acceleration = acceleration[:6].copy()
            tau_model = fraction * (generalized - jacobians.T @ wrench)
        if fraction < 1.0:  # the harness holds the pelvis: fixed-base inverse dynamics
            velocity[:6] = 0.0
            acceleration[:6] = 0.0
            tau_model = tau_model + (1.0 - fraction) * pin.rnea(model, data, full_q, velocity, acceleration)
        tau = np.empty(len(self.joint_names))
        tau[self._to_model] = tau_model[self._v_index]
        return tau
