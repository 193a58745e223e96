"""The controller interface shared by PD, computed torque and the neuro-adaptive controller.

A controller maps one stamped joint state (q, q') and a joint reference (q_d, q_d', q_d'') to
joint efforts (N m) in the order of ``joint_names``. The base class owns the checks every
controller needs: vector shapes, non-finite inputs (no control law runs, zero effort, counted),
and the torque limits from the URDF (clamp and count, :class:`TorqueLimiter`). Subclasses
implement :meth:`Controller._efforts` only.

Sign conventions (thesis eq. 7.2-7.3): e = q_d - q, r = e' + Lambda e.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_common.errors import NdError


class ControlError(NdError):
    """A controller was built or called with inputs that do not fit it."""


@dataclass(frozen=True, slots=True)
class ControllerDiagnostics:
    """What a controller reports after a call (published on /nd_control/*, in its statistics): ||e||
    and ||r|| of the last call, the torque limiter's and the input check's counts since the last reset.
    ``weight_norm`` (||Z_hat||_F) and ``fallback`` (a network failed) are an adaptive controller's:
    None for the others."""

    error_norm: float
    filtered_error_norm: float
    saturations: int
    saturated_calls: int
    non_finite_efforts: int
    invalid_inputs: int
    peak_abs_effort_n_m: float
    weight_norm: float | None = None
    fallback: bool | None = None

    def as_dict(self) -> dict[str, float]:
        """Flat floats, for the statistics file (a missing weight norm or fallback as 0, as before)."""
        return {"error_norm": self.error_norm, "filtered_error_norm": self.filtered_error_norm,
                "saturations": float(self.saturations), "saturated_calls": float(self.saturated_calls),
                "non_finite_efforts": float(self.non_finite_efforts), "invalid_inputs": float(self.invalid_inputs),
                "peak_abs_effort_n_m": self.peak_abs_effort_n_m,
                "weight_norm": 0.0 if self.weight_norm is None else self.weight_norm,
                "fallback": float(bool(self.fallback))}


def per_joint(values: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """A gain given as one value (broadcast) or one value per joint, as a float vector."""
    array = np.atleast_1d(np.asarray(values, dtype=float))
    if array.shape == (1,):
        array = np.full(n, array[0])
    if array.shape != (n,):
        raise ControlError(f"{name}: expected 1 or {n} values", got=len(array))
    return array


class TorqueLimiter:
    """Clamps efforts to +-limit per joint and counts what it clamps.

    Non-finite efforts become 0 N m (counted in ``non_finite``): nothing unbounded leaves.
    """

    def __init__(self, limits_n_m: NDArray[np.float64]) -> None:
        limits = np.asarray(limits_n_m, dtype=float)
        if limits.ndim != 1 or np.any(~np.isfinite(limits)) or np.any(limits <= 0):
            raise ControlError("torque limits must be finite and positive", limits=limits.tolist())
        self.limits_n_m = limits
        self.saturations = 0  # joint-samples clamped since the last reset
        self.saturated_calls = 0  # calls with at least one clamped joint
        self.non_finite = 0
        self.peak_abs_n_m = 0.0  # largest |effort| sent, after clamping

    def clamp(self, effort_n_m: NDArray[np.float64]) -> NDArray[np.float64]:
        effort = np.asarray(effort_n_m, dtype=float)
        bad = ~np.isfinite(effort)
        if bad.any():
            self.non_finite += int(bad.sum())
            effort = np.where(bad, 0.0, effort)
        over = np.abs(effort) > self.limits_n_m
        if over.any():
            self.saturations += int(over.sum())
            self.saturated_calls += 1
            effort = np.clip(effort, -self.limits_n_m, self.limits_n_m)
        self.peak_abs_n_m = max(self.peak_abs_n_m, float(np.max(np.abs(effort), initial=0.0)))
        return effort

    def reset(self) -> None:
        self.saturations = self.saturated_calls = self.non_finite = 0
        self.peak_abs_n_m = 0.0


class Controller(ABC):
    """Maps a stamped joint state and a joint reference to efforts (N m, order = ``joint_names``)."""

    def __init__(self, joint_names: Sequence[str], torque_limits_n_m: NDArray[np.float64]) -> None:
        self.joint_names: tuple[str, ...] = tuple(joint_names)
        if len(set(self.joint_names)) != len(self.joint_names) or not self.joint_names:
            raise ControlError("joint names must be unique and non-empty", joint_names=self.joint_names)
        limits = np.asarray(torque_limits_n_m, dtype=float)
        if limits.shape != (self.n_joints,):
            raise ControlError("one torque limit per joint expected", n_joints=self.n_joints, got=limits.shape)
        self.limiter = TorqueLimiter(limits)
        self.invalid_inputs = 0
        self._error_norm = 0.0
        self._filtered_error_norm = 0.0

    #: optional extra damping on the joints of the feet on the ground (nd_control.stance_damping)
    stance_damping: StanceDampingTerm | None = None

    def attach_stance_damping(self, damping: StanceDampingTerm) -> None:
        """Add ``damping.torques(q', q_d')`` to the control law, its contact ramps fed by update_contacts."""
        self.stance_damping = damping

    #: optional bound on the loaded feet's ankle torques (nd_control.cop_limit)
    cop_limit: CopLimitTerm | None = None

    def attach_cop_limit(self, limit: CopLimitTerm) -> None:
        """Bound the efforts with ``limit.bound`` (after the stance damping, before the torque limits)."""
        self.cop_limit = limit

    #: a contact-aware gravity model (the load-shared prior) that update_contacts feeds
    contact_gravity: ContactGravityModel | None = None

    def follow_gravity_contacts(self, gravity_model: GravityModel | InverseDynamicsModel | None) -> None:
        """Feed ``gravity_model``'s contact ramps from update_contacts when it follows the contacts."""
        self.contact_gravity = gravity_model if isinstance(gravity_model, ContactGravityModel) else None

    @property
    def uses_contacts(self) -> bool:
        """Whether a term follows the contacts (the node then subscribes /nd_sim/contacts)."""
        return self.stance_damping is not None or self.cop_limit is not None or self.contact_gravity is not None

    def update_contacts(self, t_s: float, in_contact: dict[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None:
        """Which contact links touch the ground and their normal forces (N) (from the simulator), passed
        to the stance damping and (the flags) to the contact-aware gravity model."""
        if self.stance_damping is not None:
            self.stance_damping.update_contacts(t_s, in_contact, normal_force_n)
        if self.cop_limit is not None:
            self.cop_limit.update_contacts(t_s, in_contact, normal_force_n)
        if self.contact_gravity is not None:
            self.contact_gravity.update_contacts(t_s, in_contact)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def compute(self, t_s: float, q: ArrayLike, qdot: ArrayLike, q_d: ArrayLike, qdot_d: ArrayLike,
                qddot_d: ArrayLike) -> NDArray[np.float64]:
        """Efforts for the state (q, q') at sim time ``t_s`` tracking (q_d, q_d', q_d'')."""
        vectors = [np.asarray(v, dtype=float) for v in (q, qdot, q_d, qdot_d, qddot_d)]
        for name, vector in zip(("q", "qdot", "q_d", "qdot_d", "qddot_d"), vectors, strict=True):
            if vector.shape != (self.n_joints,):
                raise ControlError(f"{name} has the wrong length", expected=self.n_joints, got=vector.shape)
        if not math.isfinite(t_s + float(np.concatenate(vectors).sum())):  # any nan / inf (or overflow)
            self.invalid_inputs += 1
            return np.zeros(self.n_joints)
        effort = self._efforts(float(t_s), *vectors)
        if self.stance_damping is not None:
            effort = effort + self.stance_damping.torques(vectors[1], vectors[3])
        if self.cop_limit is not None:
            effort = self.cop_limit.bound(effort)
        return self.limiter.clamp(effort)

    @abstractmethod
    def _efforts(self, t_s: float, q: NDArray[np.float64], qdot: NDArray[np.float64], q_d: NDArray[np.float64],
                 qdot_d: NDArray[np.float64],
                 qddot_d: NDArray[np.float64]) -> NDArray[np.float64]:
        """The control law, before the torque limits."""

    def _record_errors(self, e: NDArray[np.float64], r: NDArray[np.float64]) -> None:
        self._error_norm = float(np.linalg.norm(e))
        self._filtered_error_norm = float(np.linalg.norm(r))

    def diagnostics(self) -> ControllerDiagnostics:
        """Error norms of the last call, counters since the last reset (adaptive controllers add theirs)."""
        limiter = self.limiter
        return ControllerDiagnostics(self._error_norm, self._filtered_error_norm, limiter.saturations,
                                     limiter.saturated_calls, limiter.non_finite, self.invalid_inputs,
                                     limiter.peak_abs_n_m)

    def reset(self) -> None:
        """Forget internal state (adaptive weights, clocks) and counters."""
        self.limiter.reset()
        self.invalid_inputs = 0
        self._error_norm = self._filtered_error_norm = 0.0


class StanceDampingTerm(Protocol):
    """An extra damping term that follows the contacts (nd_control.stance_damping.StanceDamping)."""

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None: ...

    def torques(self, qdot: NDArray[np.float64], qdot_d: NDArray[np.float64]) -> NDArray[np.float64]: ...


class CopLimitTerm(Protocol):
    """A bound on the efforts that follows the contacts (nd_control.cop_limit.CopLimit)."""

    limited_samples: int

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None: ...

    def bound(self, effort: NDArray[np.float64]) -> NDArray[np.float64]: ...


class GravityModel(Protocol):
    """What a gravity term needs: g(q) in the controller's joint order (PD's gravity compensation, the
    NAC's prior); a contact-aware one also has ``update_contacts(t_s, in_contact)``."""

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]: ...


@runtime_checkable
class ContactGravityModel(GravityModel, Protocol):
    """A gravity term that follows the contacts (nd_control.load_sharing's contact-phase gravity)."""

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool]) -> None: ...


class DynamicsModel(Protocol):
    """What PD (gravity) and computed torque need from a model: nd_model.robot_model.RobotModel,
    or the numpy PlanarArm of the tests. Vectors in the model's own joint order."""

    def mass_matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]: ...

    def bias_forces(self, q: NDArray[np.float64], qdot: NDArray[np.float64]) -> NDArray[np.float64]: ...

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]: ...


@runtime_checkable
class InverseDynamicsModel(Protocol):
    """Joint torques for joint accelerations at a state, in the controller's joint order (a humanoid's
    contact-consistent inverse dynamics, nd_control.contact_dynamics)."""

    def torques(self, q: NDArray[np.float64], qdot: NDArray[np.float64],
                joint_acceleration: NDArray[np.float64]) -> NDArray[np.float64]: ...


class JointOrderedModel:
    """A DynamicsModel seen in the controller's joint order (the model may list its joints in another
    order or have more joints; the others are held at zero position and velocity)."""

    def __init__(self, model: DynamicsModel, model_joint_names: Sequence[str], joint_names: Sequence[str]) -> None:
        names = list(model_joint_names)
        missing = [n for n in joint_names if n not in names]
        if missing:
            raise ControlError("joints not in the dynamics model", missing=missing, known=names)
        self.model = model
        self.n_model = len(names)
        self.index: NDArray[np.intp] = np.array([names.index(n) for n in joint_names], dtype=int)
        self.identity = self.n_model == len(joint_names) and np.array_equal(self.index, np.arange(self.n_model))

    def _full(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.identity:
            return v
        full = np.zeros(self.n_model)
        full[self.index] = v
        return full

    def mass_matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        mass = self.model.mass_matrix(self._full(q))
        return mass if self.identity else mass[np.ix_(self.index, self.index)]

    def bias_forces(self, q: NDArray[np.float64], qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        bias: NDArray[np.float64] = self.model.bias_forces(self._full(q), self._full(qdot))[self.index]
        return bias

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        gravity: NDArray[np.float64] = self.model.gravity_torques(self._full(q))[self.index]
        return gravity


def urdf_torque_limits(effort_limits_n_m: NDArray[np.float64], model_joint_names: Sequence[str], joint_names: Sequence[str],
                       scale: float = 1.0, fallback_n_m: float = 100.0) -> NDArray[np.float64]:
    """Per-joint |effort| limits (N m) in ``joint_names`` order from the URDF's ``<limit effort>``,
    times ``scale``; joints whose URDF limit is missing, zero or infinite get ``fallback_n_m``."""
    names = list(model_joint_names)
    missing = [n for n in joint_names if n not in names]
    if missing:
        raise ControlError("joints not in the robot model", missing=missing, known=names)
    limits = np.asarray(effort_limits_n_m, dtype=float)[[names.index(n) for n in joint_names]]
    limits = np.where(np.isfinite(limits) & (limits > 0) & (limits < 1e12), limits, fallback_n_m)
    scaled: NDArray[np.float64] = scale * limits
    return scaled
