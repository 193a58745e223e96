"""Closed-loop inverse kinematics (eq. 2.9) integrated with RK4, with any inverse provider.

    qdot_d = X (xdot_d + K e),   e = x_d - f(q_d)                     # eq. 2.9, 2.6

X is a static inverse of A = J(q_d) (exact, pinv, DLS, variable DLS) or the M-ZNN state, which is
then integrated jointly with q_d: the RK4 state is (q_d, X), and each stage evaluates J(q), dJ/dt
along the stage's qdot, and the neuro-dynamics (eq. 6.19). Between two reference samples x_d,
xdot_d come from cubic Hermite interpolation (``nd_ik.interpolation``).

The joint acceleration reference is exact for the integrated model:

    qddot_d = Xdot (xdot_d + K e) + X (xddot_d + K edot),   edot = xdot_d - J qdot_d   (eq. 2.8)

with Xdot the neuro-dynamics (M-ZNN) or the exact derivative of the static formula.

Safety: after every step the M-ZNN state is checked: non-finite values, the residual ||X M - A^T||_F
above ``divergence_bound`` * ||A||_F, the residual growing more than ``growth_factor`` x in one step
once above ``growth_floor`` * ||A||_F (an unstable RK4 mode amplifies by 1e3..1e5 per step, so this
catches it while X is still accurate), or a joint step faster than ``max_joint_speed``; a diverged step
is recomputed with the direct DLS inverse of the same lambda and X is reset to A^dagger (counted
in ``divergence_resets``), so a diverged X never reaches an output. Joint positions are clamped
to the URDF limits (counted); the rate of a clamped joint moving outwards is zeroed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, overload

import numpy as np

from nd_common.records import TaskReference, TaskSample
from nd_ik.errors import IkError
from nd_ik.ik_params import ClikParams, InverseParams
from nd_ik.interpolation import HermiteSegment
from nd_ik.inverses import (
    DampedLeastSquares,
    ExactInverse,
    InverseProvider,
    PseudoInverse,
    VariableDamping,
    conditioning,
)
from nd_ik.jacobian_rate import METHODS, analytic_supported, jacobian_rate
from nd_ik.mzn import MZnn, diverged
from nd_ik.tasks import TaskStack
from nd_model.robot_model import RobotModel

INVERSE_KINDS = {
    "mzn": (MZnn, ("gamma", "damping", "p", "zeta", "kernel")),
    "pinv": (PseudoInverse, ("rcond",)),
    "inverse": (ExactInverse, ()),
    "dls": (DampedLeastSquares, ("damping",)),
    "variable_dls": (VariableDamping, ("max_damping", "epsilon")),
}


def make_inverse(kind: str | InverseParams, **params: float) -> InverseProvider:
    """Inverse provider by config name: mzn, pinv, inverse, dls, variable_dls (unknown keys raise).

    ``kind`` may also be the node's ``inverse.*`` record: then its ``kind`` names the provider and
    that kind's parameters (``inverse.<kind>.*``) are the provider's (``params`` override them).
    """
    if isinstance(kind, InverseParams):
        params = kind.arguments() | params
        kind = kind.kind
    if kind not in INVERSE_KINDS:
        raise IkError("unknown inverse kind", kind=kind, known=sorted(INVERSE_KINDS))
    cls, allowed = INVERSE_KINDS[kind]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise IkError(f"unknown parameter(s) for inverse '{kind}'", unknown=unknown, allowed=list(allowed))
    provider: InverseProvider = cls(**params)
    return provider


@dataclass(frozen=True, slots=True)
class IkDiagnostics:
    """What an IK solver reports at one stamp (published on /nd_ik/*): cond(J) and sigma_min(J) of the
    task Jacobian at the joint reference, ||x_d - f(q_d)||, and the M-ZNN residual ||X M - A^T||_F of
    the inverse used (None: the solver has no inverse state, e.g. via points and the approach)."""

    condition_number: float
    task_error: float
    sigma_min: float | None = None
    mzn_residual: float | None = None


@dataclass(frozen=True, slots=True)
class ClikDiagnostics(IkDiagnostics):
    """CLIK's step: the inverse's divergence guard and the joint-limit clamps (counts since the reset)."""

    divergence_resets: int = 0
    divergence_reset: bool = False  # this step was recomputed with the direct DLS inverse
    limit_clamps: int = 0
    clamped_joints: int = 0  # joints clamped in this step


@dataclass
class ClikResult:
    """Joint reference at one stamp (joint order = robot.joint_names) and the solver's diagnostics."""

    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray
    diagnostics: IkDiagnostics


@dataclass
class _Eval:
    qdot: np.ndarray
    xdot: np.ndarray | None
    jacobian: np.ndarray
    x_used: np.ndarray
    error: np.ndarray
    rate_term: np.ndarray
    targets: dict[str, TaskSample]


def _same_targets(a: Mapping[str, TaskSample], b: Mapping[str, TaskSample]) -> bool:
    if a.keys() != b.keys():
        return False
    fields = ("position", "quaternion_xyzw", "linear_velocity", "angular_velocity", "linear_acceleration", "angular_acceleration")
    return all(np.array_equal(getattr(a[n], f), getattr(b[n], f)) for n in a for f in fields)



def _stage(x: np.ndarray | None, h: float, xdot: np.ndarray | None) -> np.ndarray | None:
    """X + h X' for an RK4 stage (None for a static inverse, which has no X)."""
    if x is None:
        return None
    assert xdot is not None  # a dynamic inverse evaluates X'
    stage: np.ndarray = x + h * xdot
    return stage


class ClikSolver:
    """CLIK for any TaskStack; one ``step`` per IK tick, from the previous to the current reference."""

    def __init__(self, robot: RobotModel, stack: TaskStack, inverse: InverseProvider, gain_per_s: float | np.ndarray,
                 *, jacobian_rate_method: str = "auto", divergence_bound: float = 0.05,
                 growth_factor: float = 10.0, growth_floor: float = 1e-6,
                 max_joint_speed: float | np.ndarray | None = None, clamp_joint_limits: bool = True,
                 posture_gain_per_s: float = 0.0) -> None:
        gain = np.broadcast_to(np.asarray(gain_per_s, dtype=float), (stack.dim,)).copy() if np.ndim(gain_per_s) == 0 \
            else np.asarray(gain_per_s, dtype=float)
        if gain.shape != (stack.dim,) or np.any(gain < 0.0):
            raise IkError("gain_per_s must be >= 0, a scalar or one value per task row", shape=np.shape(gain_per_s),
                          task_dim=stack.dim)
        if jacobian_rate_method not in METHODS:
            raise IkError("unknown jacobian_rate_method", method=jacobian_rate_method, known=METHODS)
        if not divergence_bound > 0.0:
            raise IkError("divergence_bound must be > 0", divergence_bound=divergence_bound)
        self.robot = robot
        self.stack = stack
        self.inverse = inverse
        self.gain = gain
        if jacobian_rate_method == "auto":
            jacobian_rate_method = "analytic" if analytic_supported(robot, stack) else "directional"
        self.jacobian_rate_method = jacobian_rate_method
        self.divergence_bound = float(divergence_bound)
        self.growth_factor = float(growth_factor)
        self.growth_floor = float(growth_floor)
        self._last_residual = 0.0
        if max_joint_speed is None:
            limit = robot.velocity_limit.copy()
            limit[~np.isfinite(limit) | (limit <= 0.0)] = 100.0
            max_joint_speed = 10.0 * limit  # a step faster than 10x the URDF limit is garbage, not motion
        self.max_joint_speed = np.broadcast_to(np.asarray(max_joint_speed, dtype=float), (robot.n_joints,)).copy()
        self.clamp_joint_limits = clamp_joint_limits
        if posture_gain_per_s < 0.0:
            raise IkError("posture_gain_per_s must be >= 0", posture_gain_per_s=posture_gain_per_s)
        # null-space posture: q' += (I - X J) k (q_posture - q); q_posture = the start configuration
        self.posture_gain_per_s = float(posture_gain_per_s)
        self.posture: np.ndarray | None = None
        self._fallback = DampedLeastSquares(inverse.damping) if inverse.damping > 0.0 else DampedLeastSquares(0.05)
        self.q: np.ndarray | None = None
        self.x: np.ndarray | None = None
        self.divergence_resets = 0
        self.limit_clamps = 0
        self._cache: tuple[np.ndarray, np.ndarray | None, dict[str, TaskSample], _Eval] | None = None
        self._data = robot.model.createData()  # scratch kinematics: no Configuration outlives a call
        self._data_shifted = robot.model.createData()

    @classmethod
    def from_params(cls, robot: RobotModel, stack: TaskStack, inverse: InverseProvider,
                    params: ClikParams) -> ClikSolver:
        """From the node's ``clik.*`` record (``nd_ik.ik_params.ClikParams``)."""
        gains = [float(g) for g in params.gain_per_s]
        gain = gains[0] if len(gains) == 1 else np.array(gains)
        return cls(robot, stack, inverse, gain, jacobian_rate_method=params.jacobian_rate,
                   divergence_bound=params.divergence_bound, growth_factor=params.growth_factor,
                   growth_floor=params.growth_floor, clamp_joint_limits=params.clamp_joint_limits,
                   posture_gain_per_s=params.posture_gain_per_s)

    # --- node interface (nd_ik.node): whole task references, stamps in seconds -------------------
    def start(self, q0: np.ndarray, reference: TaskReference, t_s: float) -> ClikResult:
        """First stamp: ``reset`` at the measured joints."""
        return self.reset(q0, reference.tasks)

    def advance(self, previous: TaskReference, reference: TaskReference, t_s: float, dt_s: float) -> ClikResult:
        """Every later stamp: ``step`` from the previous reference to this one."""
        return self.step(previous.tasks, reference.tasks, dt_s)

    def statistics(self) -> dict[str, Any]:
        return {"inverse": self.inverse.describe(), "divergence_resets": self.divergence_resets,
                "limit_clamps": self.limit_clamps, "jacobian_rate": self.jacobian_rate_method}

    # --- public API -----------------------------------------------------------------------------
    def reset(self, q0: np.ndarray, reference: Mapping[str, TaskSample]) -> ClikResult:
        """Start at q0 (the measured joints); warm-start X(0) = A(q0)^dagger. Returns the output at q0."""
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (self.robot.n_joints,) or not np.all(np.isfinite(q0)):
            raise IkError("q0 must be a finite vector with one entry per joint", expected=self.robot.n_joints, got=q0.shape)
        self.q = q0.copy()
        self.posture = q0.copy()
        jacobian = self.stack.jacobian(self.robot.configuration(self.q))
        self.x = self.inverse.inverse(jacobian) if self.inverse.is_dynamic else None
        self._last_residual = 0.0
        self.divergence_resets = 0
        self.limit_clamps = 0
        self._cache = None
        return self._output(self._evaluate(self.q, self.x, dict(reference), self.inverse), reset=False, clamped=0)

    def step(self, previous: Mapping[str, TaskSample], current: Mapping[str, TaskSample], dt_s: float) -> ClikResult:
        """Integrate from the previous stamp's reference to the current one over dt_s (RK4)."""
        if self.q is None:
            raise IkError("ClikSolver.step before reset")
        segment = HermiteSegment(previous, current, dt_s)
        end = segment.sample(dt_s)
        q_new, x_new = self._rk4(segment, dt_s, self.inverse)
        final = None
        reset = False
        if self.inverse.is_dynamic:
            assert x_new is not None  # a dynamic inverse integrates X
            final = self._evaluate(q_new, x_new, end, self.inverse, checked=True)
            if final is None or self._step_diverged(q_new, x_new, final.jacobian, dt_s):
                q_new, _ = self._rk4(segment, dt_s, self._fallback)
                x_new = self.inverse.inverse(self.stack.jacobian(self.robot.configuration(q_new, data=self._data)))
                self._last_residual = 0.0
                self.divergence_resets += 1
                reset, final = True, None
        clamped = 0
        if self.clamp_joint_limits:
            limited = np.clip(q_new, self.robot.lower, self.robot.upper)
            clamped = int(np.count_nonzero(limited != q_new))
            if clamped:
                self.limit_clamps += clamped
                q_new, final = limited, None
        self.q, self.x = q_new, x_new
        if final is None:
            final = self._evaluate(self.q, self.x, end, self.inverse)
        self._cache = (self.q, self.x, final.targets, final)
        return self._output(final, reset=reset, clamped=clamped)

    def rebase(self, stack: TaskStack) -> dict[str, float]:
        """Switch to another task stack over the same joints (a humanoid's new support foot) without a
        transient: the new task Jacobian at q_d is A' = L A (the new task rates are a linear map L of the
        old ones: the same relative motions in another base), so the M-ZNN state is re-expressed as
        X' = X L^-1, which keeps q_d' = X (x_d' + K e) unchanged for re-expressed targets, and the
        posture projector I - X A unchanged. L = A' A^+ (least squares: exact when the new rows lie in the
        old rows' span). Returns the residuals before and after, and the conditioning of L."""
        if self.q is None:
            self.stack = stack
            return {}
        configuration = self.robot.configuration(self.q, data=self._data)
        old = self.stack.jacobian(configuration)
        new = stack.jacobian(configuration)
        report: dict[str, float] = {}
        if self.x is not None:
            link = new @ np.linalg.pinv(old)
            report = {"residual_before": self.inverse.residual(self.x, old), "link_condition": float(np.linalg.cond(link)),
                      "link_fit": float(np.linalg.norm(link @ old - new) / max(float(np.linalg.norm(new)), 1e-12))}
            self.x = np.linalg.solve(link.T, self.x.T).T  # X L^-1
            report["residual_after"] = self.inverse.residual(self.x, new)
            self._last_residual = report["residual_after"]
        self.stack = stack
        self._cache = None
        return report

    # --- internals ------------------------------------------------------------------------------
    def _posture_rate(self, q: np.ndarray, x: np.ndarray, jacobian: np.ndarray) -> np.ndarray:
        assert self.posture is not None  # set by reset, like q
        pull = self.posture_gain_per_s * (self.posture - q)
        rate: np.ndarray = pull - x @ (jacobian @ pull)
        return rate

    @overload
    def _evaluate(self, q: np.ndarray, x: np.ndarray | None, targets: dict[str, TaskSample],
                  provider: InverseProvider, checked: Literal[False] = False) -> _Eval: ...
    @overload
    def _evaluate(self, q: np.ndarray, x: np.ndarray | None, targets: dict[str, TaskSample],
                  provider: InverseProvider, checked: bool) -> _Eval | None: ...
    def _evaluate(self, q: np.ndarray, x: np.ndarray | None, targets: dict[str, TaskSample],
                  provider: InverseProvider, checked: bool = False) -> _Eval | None:
        """Right-hand side at (q, X); ``checked``: return None instead of computing on non-finite input."""
        if checked and not (np.all(np.isfinite(q)) and (x is None or np.all(np.isfinite(x)))):
            return None
        if self._cache is not None and provider is self.inverse:
            cached_q, cached_x, cached_targets, cached = self._cache
            if q is cached_q and x is cached_x and _same_targets(targets, cached_targets):
                return cached
        configuration = self.robot.configuration(q, data=self._data)
        jacobian = self.stack.jacobian(configuration)
        error = self.stack.error(configuration, targets)
        rate_term = self.stack.target_rate(targets) + self.gain * error
        x_used = x if provider.is_dynamic else provider.inverse(jacobian)
        assert x_used is not None  # a dynamic inverse carries X
        qdot = x_used @ rate_term
        if self.posture_gain_per_s:
            qdot = qdot + self._posture_rate(q, x_used, jacobian)
        xdot = None
        if provider.is_dynamic:
            jacobian_dot = jacobian_rate(self.robot, self.stack, q, qdot, self.jacobian_rate_method, jacobian,
                                         data=self._data_shifted)
            xdot = provider.inverse_rate(x_used, jacobian, jacobian_dot)
        return _Eval(qdot, xdot, jacobian, x_used, error, rate_term, targets)

    def _rk4(self, segment: HermiteSegment, dt_s: float, provider: InverseProvider) -> tuple[np.ndarray, np.ndarray | None]:
        q, x = self.q, self.x if provider.is_dynamic else None
        assert q is not None  # step checks that reset came first
        half = 0.5 * dt_s
        k1 = self._evaluate(q, x, segment.sample(0.0), provider)
        k2 = self._evaluate(q + half * k1.qdot, _stage(x, half, k1.xdot), segment.sample(half), provider)
        k3 = self._evaluate(q + half * k2.qdot, _stage(x, half, k2.xdot), segment.sample(half), provider)
        k4 = self._evaluate(q + dt_s * k3.qdot, _stage(x, dt_s, k3.xdot), segment.sample(dt_s), provider)
        q_new = q + dt_s / 6.0 * (k1.qdot + 2.0 * k2.qdot + 2.0 * k3.qdot + k4.qdot)
        if x is None:
            return q_new, None
        assert k1.xdot is not None and k2.xdot is not None and k3.xdot is not None and k4.xdot is not None
        return q_new, x + dt_s / 6.0 * (k1.xdot + 2.0 * k2.xdot + 2.0 * k3.xdot + k4.xdot)

    def _step_diverged(self, q_new: np.ndarray, x_new: np.ndarray, jacobian: np.ndarray, dt_s: float) -> bool:
        if np.any(np.abs(q_new - self.q) > self.max_joint_speed * dt_s):
            return True
        bad, residual = diverged(x_new, jacobian, self.inverse, self.divergence_bound)
        floor = self.growth_floor * max(float(np.linalg.norm(jacobian)), 1e-12)
        if not bad and residual > floor and residual > self.growth_factor * self._last_residual:
            bad = True
        self._last_residual = 0.0 if bad else residual
        return bad

    def _output(self, final: _Eval, *, reset: bool, clamped: int) -> ClikResult:
        provider = self.inverse
        q, qdot = self.q, final.qdot
        assert q is not None and self.posture is not None  # both set by reset
        if provider.is_dynamic:
            assert final.xdot is not None  # a dynamic inverse evaluates X'
            xdot = final.xdot
        else:
            jacobian_dot = jacobian_rate(self.robot, self.stack, q, qdot, self.jacobian_rate_method, final.jacobian,
                                         data=self._data_shifted)
            xdot = provider.inverse_rate(final.x_used, final.jacobian, jacobian_dot)
        error_rate = self.stack.target_rate(final.targets) - final.jacobian @ qdot
        task_acceleration = self.stack.target_rate_derivative(final.targets) + self.gain * error_rate
        qddot = xdot @ final.rate_term + final.x_used @ task_acceleration
        if self.posture_gain_per_s:
            # d/dt (I - X J) k (q_p - q) = -(X' J + X J') k (q_p - q) - (I - X J) k q'
            jacobian_dot = jacobian_rate(self.robot, self.stack, q, qdot, self.jacobian_rate_method, final.jacobian,
                                         data=self._data_shifted)
            pull = self.posture_gain_per_s * (self.posture - q)
            projector = np.eye(self.robot.n_joints) - final.x_used @ final.jacobian
            qddot = qddot - (xdot @ final.jacobian + final.x_used @ jacobian_dot) @ pull \
                - self.posture_gain_per_s * projector @ qdot
        qdot, qddot = qdot.copy(), qddot.copy()
        if self.clamp_joint_limits:
            at_lower = (q <= self.robot.lower) & (qdot < 0.0)
            at_upper = (q >= self.robot.upper) & (qdot > 0.0)
            qdot[at_lower | at_upper] = 0.0
            qddot[at_lower | at_upper] = 0.0
        condition_number, sigma_min = conditioning(final.jacobian)
        diagnostics = ClikDiagnostics(condition_number, float(np.linalg.norm(final.error)), sigma_min,
                                      provider.residual(final.x_used, final.jacobian), self.divergence_resets,
                                      reset, self.limit_clamps, clamped)
        return ClikResult(q.copy(), qdot, qddot, diagnostics)
