"""The chapter-5 pipeline as a streaming planner: via-point IK plus a joint path to each new via point.

Thesis section 5.3.1: solve the IK at the next via point (seeded from the previous solution) and plan
a joint path from the current via-point configuration to it, by (a) linear interpolation, the
singularity-unaware baseline, or (b) the superquadric APF planner. The node calls
``add_via_point`` when the trajectory node announces via point i+1 (at the moment via point i is
reached), so the segment [t_i, t_{i+1}] is planned before it is needed, and ``sample`` at every stamp.

Via-point IK.
* ``pinv`` (the baseline, deliberately singularity-unaware): Newton q <- q + J^+ e with full steps.
  Near a singular configuration J^+ amplifies the error by 1 / sigma_min and the iterate can land on
  another IK branch (the thesis's failure: cond(J) and |qdot| spike).
* ``aware`` (the APF pipeline: it knows the singular configurations): damped Newton
  q <- q + J^T (J J^T + lambda^2 I)^-1 e with the step clipped and never entering a buffer box
  (so it stays on the seed's branch where the singular set separates branches), then, for redundant
  tasks, a gradient-projection step on the APF's repulsive potential, -(I - J^+ J) k_null grad U_rep
  (Liegeois; the same potential as the path planner), re-projected onto the task. If the goal has no
  solution outside the buffers, plain damped Newton finishes (counted in ``buffer_entries``).

Every solution is brought into the URDF joint limits by multiples of 2 pi (the representative
nearest to the seed: the same configuration), clamped if none fits (counted).

Time parametrisation of a segment [t_a, t_b].
* linear: q(t) = q_a + (t - t_a) / (t_b - t_a) (q_b - q_a): constant velocity, zero acceleration
  (the thesis's linear interpolation; the velocity jumps at via points).
* apf: the gradient-descent polyline is resampled at uniform arc length, joined by cubic Hermite
  pieces with central-difference tangents (C1 in joint space) and traversed at constant joint-space
  speed L / (t_b - t_a); qdot = q'(s) L / T, qddot = q''(s) (L / T)^2.
After the last announced via time the planner holds the last via-point configuration (qdot = 0).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from nd_common.records import TaskReference, TaskSample
from nd_common.stamps import seconds
from nd_ik.apf import ApfPlanner, ApfSettings, SuperquadricRepulsion
from nd_ik.clik import ClikResult, IkDiagnostics
from nd_ik.errors import IkError
from nd_ik.ik_params import ViaParams
from nd_ik.inverses import conditioning, dls_inverse
from nd_ik.singularity_map import SingularConfiguration, singularity_map
from nd_ik.tasks import TaskStack
from nd_model.robot_model import RobotModel

METHODS = ("linear", "apf")
IK_METHODS = ("pinv", "aware")
#: One Newton step from (q, iteration, task error, Jacobian); None stops the iteration, not converged.
NewtonStep = Callable[[np.ndarray, int, np.ndarray, np.ndarray], np.ndarray | None]
#: The planner's counters since the last reset, in the order ``diagnostics`` publishes them.
COUNTERS = ("via_points", "ik_iterations", "ik_failures", "apf_iterations", "apf_stalls", "apf_escapes",
            "apf_gain_reductions", "apf_forced", "buffer_entries", "limit_clamps")


@dataclass
class NullSpaceSettings:
    """The aware IK's gradient projection on U_rep: -(I - J^+ J) gain grad U_rep, split into ``passes``
    steps of at most ``max_step_rad`` each over a via-point interval."""

    gain: float = 100.0
    passes: int = 3
    max_step_rad: float = 0.05


@dataclass
class IkSettings:
    """Via-point IK settings (SI units): Newton iterations, then (aware IK) the null-space descent."""

    tolerance: float = 1e-10
    max_iterations: int = 100
    damping: float = 0.01
    max_step_rad: float = 0.2
    null: NullSpaceSettings = field(default_factory=NullSpaceSettings)


@dataclass
class ViaPointReport:
    """What solving and planning one via point took."""

    t_s: float
    q: np.ndarray
    ik_iterations: int
    ik_converged: bool
    condition_number: float
    path_length_rad: float
    apf_iterations: int = 0
    apf_stalls: int = 0
    apf_escapes: int = 0
    apf_gain_reductions: int = 0
    apf_forced: bool = False
    buffer_entry: bool = False

    def counts(self) -> dict[str, int]:
        """What this via point adds to the planner's counters (``COUNTERS`` but ``limit_clamps``)."""
        return {"via_points": 1, "ik_iterations": self.ik_iterations, "ik_failures": int(not self.ik_converged),
                "apf_iterations": self.apf_iterations, "apf_stalls": self.apf_stalls, "apf_escapes": self.apf_escapes,
                "apf_gain_reductions": self.apf_gain_reductions, "apf_forced": int(self.apf_forced),
                "buffer_entries": int(self.buffer_entry)}


class LinearSegment:
    """Constant-velocity joint interpolation between two via-point solutions."""

    def __init__(self, t0: float, t1: float, q0: np.ndarray, q1: np.ndarray) -> None:
        self.t0, self.t1, self.q0, self.q1 = t0, t1, q0, q1
        self.velocity = (q1 - q0) / (t1 - t0)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.q0 + (t - self.t0) * self.velocity, self.velocity.copy(), np.zeros_like(self.q0)


class PathSegment:
    """A joint path traversed at constant arc-length speed: C1 cubic Hermite through uniform-arc samples."""

    def __init__(self, t0: float, t1: float, points: np.ndarray, samples: int | None = None) -> None:
        self.t0, self.t1 = t0, t1
        points = np.asarray(points, dtype=float)
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        keep = np.concatenate([[True], steps > 1e-12])
        points, arc = points[keep], np.concatenate([[0.0], np.cumsum(steps[steps > 1e-12])])
        self.length = float(arc[-1])
        if self.length == 0.0 or len(points) < 3:
            self._linear = LinearSegment(t0, t1, points[0], points[-1])
            return
        self._linear = None
        count = samples or int(np.clip(np.ceil(self.length / 0.01), 4, 400))
        s = np.linspace(0.0, self.length, count + 1)
        self.nodes = np.column_stack([np.interp(s, arc, points[:, j]) for j in range(points.shape[1])])
        self.ds = self.length / count
        tangents = np.empty_like(self.nodes)
        tangents[1:-1] = (self.nodes[2:] - self.nodes[:-2]) / (2.0 * self.ds)
        tangents[0] = (self.nodes[1] - self.nodes[0]) / self.ds
        tangents[-1] = (self.nodes[-1] - self.nodes[-2]) / self.ds
        self.tangents = tangents
        self.speed = self.length / (t1 - t0)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._linear is not None:
            return self._linear.sample(t)
        s = np.clip((t - self.t0) * self.speed, 0.0, self.length)
        k = min(int(s / self.ds), len(self.nodes) - 2)
        tau = s / self.ds - k
        p0, p1, m0, m1 = self.nodes[k], self.nodes[k + 1], self.tangents[k] * self.ds, self.tangents[k + 1] * self.ds
        t2, t3 = tau * tau, tau * tau * tau
        q = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + tau) * m0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1
        dq_dtau = (6 * t2 - 6 * tau) * p0 + (3 * t2 - 4 * tau + 1) * m0 + (-6 * t2 + 6 * tau) * p1 + (3 * t2 - 2 * tau) * m1
        d2q_dtau2 = (12 * tau - 6) * p0 + (6 * tau - 4) * m0 + (-12 * tau + 6) * p1 + (6 * tau - 2) * m1
        rate = self.speed / self.ds
        return q, dq_dtau * rate, d2q_dtau2 * rate * rate


@dataclass
class PlannerTotals:
    """The counters (``COUNTERS``) and the worst via-point cond(J) since the last reset."""

    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(COUNTERS, 0))
    max_via_condition_number: float = 0.0
    reports: list[ViaPointReport] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class PlannerDiagnostics:
    """The planner's counters (``COUNTERS``) and the worst via-point cond(J) since the last reset."""

    counts: Mapping[str, int]
    max_via_condition_number: float

    def as_dict(self) -> dict[str, float]:
        """Flat, for the node's statistics and the benches' JSON (counts as floats)."""
        return {**{key: float(count) for key, count in self.counts.items()},
                "max_via_condition_number": self.max_via_condition_number}


@dataclass(frozen=True, slots=True)
class ViaPointDiagnostics(IkDiagnostics):
    """A via-point sample: cond(J), sigma_min and the task error at the joint reference, and the
    planner's totals (no inverse state: ``mzn_residual`` is None)."""

    planner: PlannerDiagnostics | None = None


class ViaPointPlanner:
    """Via-point IK + linear or APF joint paths, sampled at any stamp."""

    def __init__(self, robot: RobotModel, stack: TaskStack, method: str = "linear", *, ik: str | None = None,
                 singularities: Sequence[SingularConfiguration] | None = None, buffer_width_rad: float = 0.3,
                 repulsion_gain: float = 1e-3, repulsion_alpha: float = 4.0, repulsion_beta_n: float = 1.0,
                 apf: ApfSettings | None = None, ik_settings: IkSettings | None = None, keep_reports: bool = True,
                 map_resolution: int = 24) -> None:
        if method not in METHODS:
            raise IkError("unknown via-point planning method", method=method, known=METHODS)
        ik = ik or ("pinv" if method == "linear" else "aware")
        if ik not in IK_METHODS:
            raise IkError("unknown via-point IK method", ik=ik, known=IK_METHODS)
        self.robot, self.stack, self.method, self.ik = robot, stack, method, ik
        self.ik_settings = ik_settings or IkSettings()
        self.repulsions: list[SuperquadricRepulsion] = []
        if method == "apf" or ik == "aware":
            found = list(singularities) if singularities is not None else \
                singularity_map(robot, stack, resolution=map_resolution)
            self.singularities = found
            self.repulsions = [s.repulsion(buffer_width_rad, gain=repulsion_gain, alpha=repulsion_alpha,
                                           beta_n=repulsion_beta_n) for s in found]
        else:
            self.singularities = list(singularities or [])
        self.apf = ApfPlanner(self.repulsions, apf) if method == "apf" else None
        self.keep_reports = keep_reports
        self._data = robot.model.createData()
        self.segments: list[LinearSegment | PathSegment] = []
        self.q_last: np.ndarray | None = None
        self.t_last: float | None = None
        self.totals = PlannerTotals()

    @classmethod
    def from_params(cls, robot: RobotModel, stack: TaskStack, params: ViaParams) -> ViaPointPlanner:
        """From the node's ``via.*`` record (``nd_ik.ik_params.ViaParams``)."""
        a = params.apf
        apf = ApfSettings(kappa=a.kappa, eta=a.eta, max_step_rad=a.max_step_rad, tolerance_rad=a.tolerance_rad,
                          max_iterations=a.max_iterations)
        ik = IkSettings(tolerance=params.ik_tolerance, max_iterations=params.ik_max_iterations,
                        damping=params.ik_damping, null=NullSpaceSettings(gain=params.ik_null_gain))
        return cls(robot, stack, params.method, ik=params.ik or None,
                   buffer_width_rad=params.buffer_width_rad, repulsion_gain=params.repulsion_gain,
                   repulsion_alpha=params.repulsion_alpha, repulsion_beta_n=params.repulsion_beta_n,
                   apf=apf, ik_settings=ik, keep_reports=False, map_resolution=params.map_resolution)

    # --- node interface (nd_ik.node): via points arrive with the task reference ------------------------
    def start(self, q0: np.ndarray, reference: TaskReference, t_s: float) -> ClikResult:
        """First stamp: start at the measured joints, take the announced via point, sample."""
        self.reset(q0, t_s)
        self._take_via_point(reference)
        return self._result(reference, t_s)

    def advance(self, previous: TaskReference, reference: TaskReference, t_s: float, dt_s: float) -> ClikResult:
        """Every later stamp: plan to a newly announced via point, then sample at t_s."""
        self._take_via_point(reference)
        return self._result(reference, t_s)

    def statistics(self) -> dict[str, Any]:
        return {"method": self.method, "ik": self.ik, **self.diagnostics.as_dict()}

    def _take_via_point(self, reference: TaskReference) -> None:
        via = reference.via_point
        if via is not None and seconds(via.time_ns) > self.t_last + 1e-9:
            self.add_via_point(seconds(via.time_ns), via.tasks)

    def _result(self, reference: TaskReference, t_s: float) -> ClikResult:
        q, qdot, qddot = self.sample(t_s)
        configuration = self.robot.configuration(q, data=self._data)
        condition_number, sigma_min = conditioning(self.stack.jacobian(configuration))
        task_error = float(np.linalg.norm(self.stack.error(configuration, reference.tasks)))
        return ClikResult(q, qdot, qddot, ViaPointDiagnostics(condition_number, task_error, sigma_min,
                                                              planner=self.diagnostics))

    # --- public API ---------------------------------------------------------------------------------
    def reset(self, q0: np.ndarray, t0_s: float) -> None:
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (self.robot.n_joints,) or not np.all(np.isfinite(q0)):
            raise IkError("q0 must be a finite vector with one entry per joint", expected=self.robot.n_joints, got=q0.shape)
        self.q_last, self.t_last = q0.copy(), float(t0_s)
        self.segments = []
        self.totals = PlannerTotals()

    def add_via_point(self, t_s: float, targets: Mapping[str, TaskSample]) -> ViaPointReport:
        """Solve the IK at the via point (seed: the previous solution) and plan the segment to it."""
        if self.q_last is None:
            raise IkError("add_via_point before reset")
        if not t_s > self.t_last:
            raise IkError("via-point times must increase", t_s=t_s, previous_t_s=self.t_last)
        if self.ik == "pinv":
            q, iterations, converged = self._newton_pinv(self.q_last, targets)
            entry = False
        else:
            q, iterations, converged, entry = self._newton_aware(self.q_last, targets, t_s - self.t_last)
        q = self._into_limits(q, self.q_last)
        report = ViaPointReport(t_s, q.copy(), iterations, converged, conditioning(self._jacobian(q))[0],
                                float(np.linalg.norm(q - self.q_last)), buffer_entry=entry)
        if self.method == "linear":
            segment: LinearSegment | PathSegment = LinearSegment(self.t_last, t_s, self.q_last.copy(), q.copy())
        else:
            path = self.apf.plan(self.q_last, q)
            segment = PathSegment(self.t_last, t_s, path.points)
            report.path_length_rad = path.length_rad
            report.apf_iterations, report.apf_stalls = path.iterations, path.stalls
            report.apf_escapes, report.apf_gain_reductions = path.tangential_escapes, path.gain_reductions
            report.apf_forced = path.forced
        self.segments.append(segment)
        if len(self.segments) > 8:
            self.segments = self.segments[-8:]
        self.q_last, self.t_last = q, float(t_s)
        self._account(report)
        return report

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint reference (q, qdot, qddot) at t_s."""
        if self.q_last is None:
            raise IkError("sample before reset")
        for segment in reversed(self.segments):
            if segment.t0 <= t_s <= segment.t1:
                return segment.sample(t_s)
        if self.segments and t_s < self.segments[0].t0:
            q0 = self.segments[0].sample(self.segments[0].t0)[0]
            return q0, np.zeros_like(q0), np.zeros_like(q0)
        return self.q_last.copy(), np.zeros_like(self.q_last), np.zeros_like(self.q_last)

    @property
    def diagnostics(self) -> PlannerDiagnostics:
        t = self.totals
        return PlannerDiagnostics(MappingProxyType(dict(t.counts)), t.max_via_condition_number)

    # --- IK -----------------------------------------------------------------------------------------
    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        return self.stack.jacobian(self.robot.configuration(q, data=self._data))

    def _error_and_jacobian(self, q: np.ndarray, targets: Mapping[str, TaskSample]) -> tuple[np.ndarray, np.ndarray]:
        configuration = self.robot.configuration(q, data=self._data)
        return self.stack.error(configuration, targets), self.stack.jacobian(configuration)

    def _newton(self, seed: np.ndarray, targets: Mapping[str, TaskSample], step_of: NewtonStep) -> tuple[np.ndarray, int, bool]:
        """q <- q + step_of(q, iteration, e, J) until |e| < tolerance (converged) or ``max_iterations``;
        a ``None`` step stops early, not converged. Returns (q, iterations, converged)."""
        settings = self.ik_settings
        q = seed.copy()
        for iteration in range(settings.max_iterations + 1):
            error, jacobian = self._error_and_jacobian(q, targets)
            if float(np.linalg.norm(error)) < settings.tolerance:
                return q, iteration, True
            if iteration == settings.max_iterations:
                break
            step = step_of(q, iteration, error, jacobian)
            if step is None:
                return q, iteration, False
            q = q + step
        return q, settings.max_iterations, False

    def _newton_pinv(self, seed: np.ndarray, targets: Mapping[str, TaskSample]) -> tuple[np.ndarray, int, bool]:
        return self._newton(seed, targets, lambda q, iteration, error, jacobian: np.linalg.pinv(jacobian) @ error)

    def _into_limits(self, q: np.ndarray, seed: np.ndarray) -> np.ndarray:
        """Shift each revolute solution by multiples of 2 pi to the representative within the URDF
        limits nearest to the seed (the same configuration); clamp if none fits."""
        out = q.copy()
        lower, upper = self.robot.lower, self.robot.upper
        for j in range(q.size):
            if not (np.isfinite(lower[j]) and np.isfinite(upper[j])) or upper[j] - lower[j] < 2 * np.pi:
                continue
            shifts = np.arange(np.ceil((lower[j] - q[j]) / (2 * np.pi)), np.floor((upper[j] - q[j]) / (2 * np.pi)) + 1)
            if shifts.size:
                candidates = q[j] + 2 * np.pi * shifts
                out[j] = candidates[np.argmin(np.abs(candidates - seed[j]))]
        clamped = np.clip(out, lower, upper)
        self.totals.counts["limit_clamps"] += int(np.count_nonzero(clamped != out))
        return clamped

    def _inside(self, q: np.ndarray) -> bool:
        return any(r.contains(q) for r in self.repulsions)

    def _newton_damped(self, seed: np.ndarray, targets: Mapping[str, TaskSample], walls: bool) -> tuple[np.ndarray, int, bool]:
        settings = self.ik_settings
        walls = walls and not self._inside(seed)

        def step_of(q: np.ndarray, iteration: int, error: np.ndarray, jacobian: np.ndarray) -> np.ndarray | None:
            step = dls_inverse(jacobian, settings.damping if iteration < settings.max_iterations // 2 else 0.0) @ error \
                if settings.damping > 0.0 else np.linalg.pinv(jacobian) @ error
            norm = float(np.linalg.norm(step))
            if norm > settings.max_step_rad:
                step *= settings.max_step_rad / norm
            if walls:
                for _ in range(40):
                    if not self._inside(q + step):
                        break
                    step *= 0.5
                else:
                    return None
            return step

        return self._newton(seed, targets, step_of)

    def _newton_aware(self, seed: np.ndarray, targets: Mapping[str, TaskSample],
                      interval_s: float) -> tuple[np.ndarray, int, bool, bool]:
        null = self.ik_settings.null
        q, iterations, converged = self._newton_damped(seed, targets, walls=True)
        total = iterations
        if converged and self.stack.dim < self.robot.n_joints and self.repulsions:
            for _ in range(null.passes):
                jacobian = self._jacobian(q)
                gradient = sum((r.gradient(q) for r in self.repulsions), np.zeros_like(q))
                projector = np.eye(q.size) - np.linalg.pinv(jacobian) @ jacobian
                step = -projector @ gradient * null.gain * interval_s / null.passes
                norm = float(np.linalg.norm(step))
                if norm < 1e-12:
                    break
                if norm > null.max_step_rad:
                    step *= null.max_step_rad / norm
                trial, more, ok = self._newton_damped(q + step, targets, walls=True)
                total += more
                if not ok or self._inside(trial):
                    break
                q = trial
        entry = False
        if not converged:
            q, more, converged = self._newton_damped(q, targets, walls=False)
            total += more
            entry = self._inside(q)
        return q, total, converged, entry

    def _account(self, report: ViaPointReport) -> None:
        t = self.totals
        for key, count in report.counts().items():
            t.counts[key] += count
        t.max_via_condition_number = max(t.max_via_condition_number, report.condition_number)
        if self.keep_reports:
            t.reports.append(report)
