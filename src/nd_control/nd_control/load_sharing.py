"""Double-support gravity baseline: joint torques that hold a humanoid's weight with the load shared
between the feet.

Floating-base statics (Pinocchio's model, M nu' + h = S^T tau + sum_i J_i^T f_i, with nu = nu' = 0):

    g_base   = sum_i J_i,base^T f_i              (6 rows: the weight and its moment, balanced by the feet)
    tau      = g_joints - sum_i J_i,joints^T f_i  (the joint torques that hold that load)

f_i is the ground's wrench on foot i at its sole frame (force, moment; sole axes; ``J_i`` the LOCAL
6 x nv frame Jacobian). The six base rows leave six of the twelve wrench components free; we pick
the contact wrenches of least weighted norm (f^T W f), with heavy weights on the sole moments:
each foot's centre of pressure stays as close to its sole centre as the balance allows, and the
vertical load splits between the feet by the COM's position between them.

Plain fixed-base gravity torques (g_joints with f = 0) are not this: they hold every link as if the
pelvis were bolted down and give a wrong, one-sided load (docs/ARCHITECTURE.md, Thesis pitfalls).

Frames. Gravity torques depend on the base orientation, which joint states alone do not give. By
default the ``reference_foot``'s sole is assumed flat on level ground (its axes world-aligned), which
is what the thesis's support-foot base frame presumes; the base orientation then follows from the
joint angles. ``gravity_torques(q, base_rotation=R)`` uses a measured base orientation instead.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.errors import NdError
from nd_control.contact_ramp import RampStep, ramp_toward
from nd_model.robot_model import RobotModel
from nd_model.rotations import quaternion_xyzw

SIDES = ("left", "right")


class LoadSharingError(NdError):
    """The load-sharing model or controller is misconfigured."""


@dataclass(frozen=True)
class LoadSharingConfig:
    """Sole frames, the foot assumed flat, and the weights of the wrench distribution.

    Weights of W (per sole wrench, sole axes): forces (N^-2) and moments ((N m)^-2). Moments weigh
    ``moment_weight / force_weight`` times more than forces: 1e4 keeps the centres of pressure within
    millimetres of the sole centres whenever the COM lies on the line between them.
    """

    left_sole_frame: str = "l_foot_sole"
    right_sole_frame: str = "r_foot_sole"
    reference_foot: str = "left"
    force_weight: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moment_weight: tuple[float, float, float] = (1e4, 1e4, 1e4)

    def sole_frame(self, side: str) -> str:
        return self.left_sole_frame if side == "left" else self.right_sole_frame


class LoadSharedGravity:
    """Gravity torques with the weight shared between the feet in contact.

    ``gravity_torques(q)`` takes and returns vectors in ``joint_names`` order (default: the robot
    model's), so it drops into any controller that takes a gravity model (a ``gravity_torques(q)``
    method), e.g. nd_control's PD controller.
    """

    def __init__(self, robot: RobotModel, joint_names: Sequence[str] | None = None,
                 config: LoadSharingConfig | None = None, contacts: Sequence[str] = SIDES) -> None:
        if not robot.floating_base:
            raise LoadSharingError("load sharing needs a floating-base model", urdf=str(robot.urdf_path))
        self.robot = robot
        self.config = config or LoadSharingConfig()
        if self.config.reference_foot not in SIDES:
            raise LoadSharingError("reference_foot must be left or right", got=self.config.reference_foot)
        weights = np.array([*self.config.force_weight, *self.config.moment_weight], dtype=float)
        if weights.shape != (6,) or np.any(weights <= 0):
            raise LoadSharingError("wrench weights must be 3 + 3 positive values", got=weights.tolist())
        self._inv_weight = 1.0 / weights
        self._sole_ids = {side: robot.frame_id(self.config.sole_frame(side)) for side in SIDES}
        names = list(robot.joint_names)
        order = tuple(joint_names) if joint_names is not None else tuple(names)
        missing = [n for n in order if n not in names]
        if missing or len(order) != len(names):
            raise LoadSharingError("joint_names must be a permutation of the model's joints", missing=missing)
        self.joint_names = order
        self._to_model = np.array([order.index(n) for n in names], dtype=int)  # model slot k <- our index
        self._data = robot.model.createData()
        self.load_weights: dict[str, float] = {}
        self.set_contacts(contacts)
        self.last_wrenches: dict[str, NDArray[np.float64]] = {}

    def set_reference_foot(self, side: str) -> None:
        """The foot taken as flat on level ground (the support foot)."""
        if side not in SIDES:
            raise LoadSharingError("reference_foot must be left or right", got=side)
        if side != self.config.reference_foot:
            self.config = replace(self.config, reference_foot=side)

    def set_load_weights(self, weights: Mapping[str, float]) -> None:
        """Soft contact set: each foot's wrench weight in the distribution is divided by its weight in
        (0, 1] (a foot at 1 is a full contact; towards 0 it carries less and less; 0 drops it)."""
        loaded = tuple(side for side in SIDES if weights.get(side, 0.0) > 0.0)
        if not loaded:
            loaded = (self.config.reference_foot,)
        self.load_weights = {side: float(min(1.0, weights.get(side, 1.0))) for side in loaded}
        self.contacts = loaded

    def set_contacts(self, contacts: Sequence[str]) -> None:
        """The feet that carry load now (both in double support, one in single support)."""
        contacts = tuple(contacts)
        if not contacts or any(c not in SIDES for c in contacts) or len(set(contacts)) != len(contacts):
            raise LoadSharingError("contacts must be distinct sides from left, right", got=contacts)
        self.contacts = contacts
        self.load_weights = {}

    def sole_id(self, side: str) -> int:
        """Pinocchio frame id of ``side``'s sole."""
        return self._sole_ids[side]

    @property
    def model_order(self) -> NDArray[np.intp]:
        """Index into ``joint_names`` order of each robot-model joint (model slot k <- our index)."""
        return self._to_model

    def full_configuration(self, q: NDArray[np.float64],
                           base_rotation: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Pinocchio configuration of joints ``q`` (``joint_names`` order), the base at the origin, rotated
        by ``base_rotation`` or, if None, so that the reference foot's sole is level."""
        q = np.asarray(q, dtype=float)
        if q.shape != (len(self.joint_names),):
            raise LoadSharingError("joint vector has the wrong length", expected=len(self.joint_names), got=q.shape)
        full = self.robot.full_q(q[self._to_model])
        if base_rotation is None:
            # base at the identity: the reference sole's pose in the base; rotate the base so that sole is level
            pin.framesForwardKinematics(self.robot.model, self._data, full)
            sole = self._data.oMf[self._sole_ids[self.config.reference_foot]]
            base_rotation = sole.rotation.T
        full[3:7] = quaternion_xyzw(base_rotation)
        return full

    def contact_wrenches(self, q: NDArray[np.float64],
                         base_rotation: NDArray[np.float64] | None = None) -> dict[str, NDArray[np.float64]]:
        """Ground wrench on each loaded foot (force N, moment N m; sole frame, at the sole origin)."""
        self._solve(q, base_rotation)
        return {side: w.copy() for side, w in self.last_wrenches.items()}

    def gravity_torques(self, q: NDArray[np.float64], base_rotation: NDArray[np.float64] | None = None,
                        support_fraction: float = 1.0) -> NDArray[np.float64]:
        """tau = g_joints - J_c,joints^T (s f) (N m, ``joint_names`` order) for the static load.

        ``support_fraction`` s in [0, 1] is the share of the weight the feet carry: 1 standing, 0 with
        the pelvis held (a harness: plain g_joints, the legs hanging); ramp it while the feet take the load.
        """
        return self._solve(q, base_rotation, float(np.clip(support_fraction, 0.0, 1.0)))

    def _solve(self, q: NDArray[np.float64], base_rotation: NDArray[np.float64] | None,
               support_fraction: float = 1.0) -> NDArray[np.float64]:
        model, data = self.robot.model, self._data
        full = self.full_configuration(q, base_rotation)
        gravity = pin.computeGeneralizedGravity(model, data, full)
        pin.computeJointJacobians(model, data, full)
        pin.updateFramePlacements(model, data)
        jacobians = [pin.getFrameJacobian(model, data, self._sole_ids[side], pin.ReferenceFrame.LOCAL)
                     for side in self.contacts]
        stacked = np.vstack(jacobians)  # (6 k) x nv
        wrench = support_fraction * self.distribute(stacked[:, :6], gravity[:6])
        self.last_wrenches = {side: wrench[6 * k:6 * k + 6] for k, side in enumerate(self.contacts)}
        tau_model = (gravity - stacked.T @ wrench)[self.robot.v_index]
        tau = np.empty(len(self.joint_names))
        tau[self._to_model] = tau_model
        return tau

    def distribute(self, base_jacobians: NDArray[np.float64], base_load: NDArray[np.float64]) -> NDArray[np.float64]:
        """The loaded feet's wrenches f (6 per foot in ``contacts`` order, sole frames) of least weighted
        norm f^T W f with sum_i J_i,base^T f_i = ``base_load`` (the generalised force on the base's six
        coordinates); ``base_jacobians``: the feet's LOCAL Jacobians' base columns, stacked (6 k x 6)."""
        base_map = base_jacobians.T  # 6 x 6k
        inv_weight = np.concatenate([self._inv_weight * self.load_weights.get(side, 1.0) for side in self.contacts])
        weighted = base_map * inv_weight
        wrench: NDArray[np.float64] = inv_weight * (base_map.T @ np.linalg.solve(weighted @ base_map.T, base_load))
        return wrench


class ContactRampedGravity:
    """Load-shared gravity for a harness start: the feet's share of the weight (the support
    fraction) ramps from 0 to 1 over ``ramp_s`` once every foot touches the ground, so the legs
    hang while the harness holds the pelvis and the release transfers almost no load.

    Walking (``follow_contacts``): after that start, the contact phase decides which feet carry the
    load: each foot's load weight ramps to 1 over ``contact_ramp_s`` while it touches and to 0 while it
    does not (single support: the support foot alone; double support: the weight shared by the
    distribution, i.e. by the COM's position between the feet), and the foot taken as flat is the
    support foot (the one in contact; in double support the one that was). ``contact_names`` maps the
    contact links (/nd_sim/contacts names) to sides."""

    def __init__(self, gravity: LoadSharedGravity, ramp_s: float = 0.3, follow_contacts: bool = False,
                 contact_ramp_s: float = 0.1, contact_names: Mapping[str, str] | None = None) -> None:
        if ramp_s < 0 or contact_ramp_s < 0:
            raise LoadSharingError("the load ramps must be >= 0 s", ramp_s=ramp_s, contact_ramp_s=contact_ramp_s)
        self.gravity = gravity
        self.joint_names = gravity.joint_names
        self.ramp_s = float(ramp_s)
        self.touchdown_s: float | None = None
        self.support_fraction = 0.0
        self.follow_contacts = follow_contacts
        self.contact_ramp_s = float(contact_ramp_s)
        self.contact_names = dict(contact_names or {"l_foot": "left", "r_foot": "right"})
        self.weights = {side: 1.0 for side in SIDES}
        self.support = gravity.config.reference_foot
        self._contact_ramp_step = RampStep(self.contact_ramp_s)
        self.support_changes = 0

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool]) -> None:
        feet = {name: v for name, v in in_contact.items() if name != "other"}  # "other": a non-foot link (a fall)
        if self.touchdown_s is None and feet and all(feet.values()):
            self.touchdown_s = t_s
        if self.touchdown_s is not None:
            self.support_fraction = 1.0 if self.ramp_s == 0 else min(1.0, (t_s - self.touchdown_s) / self.ramp_s)
        step = self._contact_ramp_step(t_s)  # every call, so the first ramp's dt starts at the last stamp
        if not self.follow_contacts or self.touchdown_s is None:
            return
        sides = {self.contact_names.get(name, name): bool(v) for name, v in feet.items()}
        for side in SIDES:
            target = 1.0 if sides.get(side, False) else 0.0
            w = self.weights[side]
            self.weights[side] = ramp_toward(w, target, step)
        down = [side for side in SIDES if sides.get(side, False)]
        if len(down) == 1 and down[0] != self.support:
            self.support = down[0]
            self.support_changes += 1
        self.gravity.set_reference_foot(self.support)
        weights = dict(self.weights)
        if weights[self.support] <= 0.0:
            weights[self.support] = 1e-3
        self.gravity.set_load_weights(weights)

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.gravity.gravity_torques(q, None, self.support_fraction)
