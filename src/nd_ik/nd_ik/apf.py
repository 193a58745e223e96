"""Superquadric artificial potential functions in joint space and the gradient planner (thesis ch. 5).

Repulsive potentials sit on singular configurations q^s (eq. 5.3-5.7), a quadratic well on the goal
(eq. 5.9), their sum is the global potential (eq. 5.10) and the path is its gradient descent
(flow chart 5.1).

Pseudo-distance. With the buffer widths w_i of the joints that the singularity depends on ("active"
joints; free joints, w_i = inf, drop out so the buffer spans them) and z_i = (q_i - q^s_i) / (w_i / 2),
eq. 5.4 (c_i = (w_i / 2) N_a^{1/(2n)}, the thesis prints the planar case N_a = 2) turns eq. 5.5 into

    K + 1 = S(n) = [ (1 / N_a) sum_i (w_i / w_1)^2 |z_i|^{2n} ]^{1/(2n)},     n = 1 / (1 - exp(-alpha beta_n K))   (5.6)

K = 0 on the n-ellipse through the corners of the buffer box, K < 0 inside it. K and n are implicit in
each other; since S grows with n and n falls with K, g(K) = S(n(K)) - 1 is decreasing and the root
of K = g(K) is unique and lies in (0, max_i |z_i| - 1]. It is found by the fixed-point iteration
K_{j+1} = g(K_j) from K_0 = max_i |z_i| - 1 (the box distance, n = inf), accelerated by Wegstein's
secant relaxation K_{j+1} = K_j + (g(K_j) - K_j) / (1 - g'_secant) and safeguarded by the bracket
in which K - g(K) changes sign: the plain iteration stalls when |g'| >= 1 (close to the buffer),
the relaxed one converges in 4-8 evaluations.
Differences are wrapped to [-pi, pi) (revolute joints: q^s and q^s + 2 pi are the same singularity).

Gradient. dU/dq = dU/dK dK/dq with dK/dq from the implicit function theorem,
dK/dq = (dS/dq) / (1 - dS/dn n'(K)), n'(K) = -alpha beta_n n (n - 1); all terms in log-space so
|z|^{2n} never overflows.

Planner. q_{i+1} = q_i - eta grad U(q_i), the step clipped to ``max_step_rad`` and halved while it
would enter a buffer, until ||q - q_f|| < eps. Gradient descent can stall short of the goal
(DESIGN 7): an equilibrium where the well and a potential balance, or a saddle in front of an
obstacle. A stall (the distance to the goal shrinking by less than ``stall_progress`` over
``stall_window`` iterations) is resolved by its cause: if an obstacle stands in the way (the
repulsive force opposes the direction to the goal and the straight way there crosses a buffer) the
planner follows its isopotential surface (the direction to the goal projected orthogonal to the
strongest repulsive gradient, within the joints the obstacle depends on, on one side) until the
straight way no longer crosses a buffer; otherwise the equilibrium lies off the goal because the
repulsions still act there, and their gains are scaled by ``annealing_factor`` (annealing). After
``max_iterations`` the remaining distance is a straight line (counted as forced). So every goal is
reached, and the diagnostics say how.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_ik.errors import IkError


def wrap(angle: ArrayLike) -> NDArray[np.float64]:
    wrapped: NDArray[np.float64] = (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
    return wrapped


@dataclass
class PseudoDistance:
    """K (eq. 5.5) at one q with the exponent n (eq. 5.6) it is consistent with."""

    k: float
    n: float
    iterations: int
    inside: bool


class SuperquadricRepulsion:
    """U_rep = A exp(-alpha K) / K around a singular configuration (eq. 5.7)."""

    def __init__(self, center: NDArray[np.float64], widths_rad: NDArray[np.float64], gain: float = 1e-3, alpha: float = 2.0,
                 beta_n: float = 1.0, periodic: bool | NDArray[np.bool_] = True, tolerance: float = 1e-12,
                 max_iterations: int = 30) -> None:
        self.center = np.asarray(center, dtype=float).copy()
        widths = np.broadcast_to(np.asarray(widths_rad, dtype=float), self.center.shape).copy()
        self.active = np.isfinite(widths)
        if not self.active.any() or np.any(widths[self.active] <= 0.0):
            raise IkError("superquadric widths must be > 0 for at least one joint (inf = free joint)", widths=widths.tolist())
        if not (gain > 0.0 and alpha > 0.0 and beta_n > 0.0):
            raise IkError("superquadric gain, alpha and beta_n must be > 0", gain=gain, alpha=alpha, beta_n=beta_n)
        self.widths = widths
        self.gain = float(gain)
        self.alpha = float(alpha)
        self.beta_n = float(beta_n)
        self.periodic = np.broadcast_to(np.asarray(periodic, dtype=bool), self.center.shape).copy()
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        half = 0.5 * widths[self.active]
        self._half: NDArray[np.float64] = half
        self._active_index: NDArray[np.intp] = np.flatnonzero(self.active)
        self._center_active: NDArray[np.float64] = self.center[self._active_index]
        self._periodic_active: NDArray[np.bool_] = self.periodic[self._active_index]
        self._log_weight = 2.0 * np.log(widths[self.active] / widths[self.active][0])  # (c_i / c_1)^2 of eq. 5.5
        self._log_count = np.log(self.active.sum())
        # K >= S(1) - 1; beyond this the potential is < exp(-30) * gain / K: no influence
        self.influence_k = 30.0 / self.alpha

    # --- eq. 5.5-5.6 -------------------------------------------------------------------------------
    def normalised_offset(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """z_i = (q_i - q^s_i) / (w_i / 2) of the active joints (wrapped for periodic joints)."""
        delta: NDArray[np.float64] = np.asarray(q, dtype=float)[self._active_index] - self._center_active
        if self._periodic_active.all():
            delta = (delta + np.pi) % (2.0 * np.pi) - np.pi
        elif self._periodic_active.any():
            delta = np.where(self._periodic_active, wrap(delta), delta)
        return delta / self._half

    def _log_terms(self, z: NDArray[np.float64], n: float) -> tuple[NDArray[np.float64], float]:
        terms = self._log_weight + n * np.log(np.maximum(z * z, 1e-300))  # 2n log|z|, |z| = 0 -> -690 n
        top = terms.max()
        return terms, top + np.log(np.exp(terms - top).sum())

    def _superquadric(self, z: NDArray[np.float64], n: float) -> float:
        """S(n) = K + 1 (eq. 5.5) for a given exponent n."""
        _, lse = self._log_terms(z, n)
        return float(np.exp((lse - self._log_count) / (2.0 * n)))

    def exponent(self, k: float) -> float:
        """n(K) = 1 / (1 - exp(-alpha beta_n K)) (eq. 5.6), K > 0."""
        return float(1.0 / -np.expm1(-self.alpha * self.beta_n * k))

    def pseudo_distance(self, q: NDArray[np.float64]) -> PseudoDistance:
        """Solve the implicit pair K = S(n(K)) - 1, n = n(K): fixed-point iteration K <- g(K), accelerated
        by Wegstein's secant relaxation and kept inside the bracket where K - g(K) changes sign."""
        z = self.normalised_offset(q)
        k_box = float(np.abs(z).max()) - 1.0  # n = inf: the box itself
        if k_box <= 0.0:
            return PseudoDistance(k_box, float("inf"), 0, True)
        low, high = 0.0, k_box  # h(K) = K - g(K) < 0 near 0 (g -> k_box), >= 0 at k_box (g <= k_box)
        k, g_k = k_box, self._superquadric(z, self.exponent(k_box)) - 1.0
        previous: tuple[float, float] | None = None
        for iteration in range(1, self.max_iterations + 1):
            if abs(k - g_k) <= self.tolerance * max(1.0, k):
                return PseudoDistance(g_k, self.exponent(g_k), iteration, False)
            if k - g_k < 0.0:
                low = max(low, k)
            else:
                high = min(high, k)
            k_next = g_k  # plain fixed-point step
            if previous is not None and previous[0] != k:
                slope = (g_k - previous[1]) / (k - previous[0])  # secant of g; g decreasing: slope <= 0
                if slope < 1.0:
                    k_next = k + (g_k - k) / (1.0 - slope)  # Wegstein
            if not low < k_next < high:
                k_next = 0.5 * (low + high)
            if high - low <= self.tolerance * max(1.0, high):
                return PseudoDistance(k_next, self.exponent(k_next), iteration, False)
            previous = (k, g_k)
            k, g_k = k_next, self._superquadric(z, self.exponent(k_next)) - 1.0
        raise IkError("superquadric pseudo-distance did not converge", q=np.asarray(q).tolist(), k=k, bracket=(low, high))

    # --- eq. 5.7 and its gradient -----------------------------------------------------------------
    def potential(self, q: NDArray[np.float64]) -> float:
        distance = self.pseudo_distance(q)
        if distance.inside:
            return float("inf")
        return float(self.gain * np.exp(-self.alpha * distance.k) / distance.k)

    def lower_bound(self, q: NDArray[np.float64]) -> float:
        """S(1) - 1 <= K: the cheap n = 1 (ellipse) pseudo-distance."""
        return self._superquadric(self.normalised_offset(q), 1.0) - 1.0

    def gradient(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """dU_rep/dq (zero on free joints and out of range); inside the buffer: the outward box normal, scaled huge."""
        grad = np.zeros_like(self.center)
        z = self.normalised_offset(q)
        if self._superquadric(z, 1.0) - 1.0 > self.influence_k:
            return grad
        distance = self.pseudo_distance(q)
        if distance.inside:
            i = int(np.argmax(np.abs(z)))
            out = np.zeros_like(z)
            out[i] = -np.sign(z[i]) if z[i] != 0.0 else -1.0
            grad[self.active] = 1e6 * self.gain * out
            return grad
        k, n = distance.k, distance.n
        terms, lse = self._log_terms(z, n)
        weights = np.exp(terms - lse)  # softmax of the terms: their shares of the sum
        s = k + 1.0
        nonzero = z != 0.0
        safe_z = np.where(nonzero, z, 1.0)
        ds_dq = np.where(nonzero, s * weights / (safe_z * self._half), 0.0)
        log_abs = np.where(nonzero, np.log(np.abs(safe_z)), 0.0)
        ds_dn = s / n * (float(weights @ log_abs) - np.log(s))
        dn_dk = -self.alpha * self.beta_n * n * (n - 1.0)
        dk_dq = ds_dq / (1.0 - ds_dn * dn_dk)
        du_dk = -self.gain * np.exp(-self.alpha * k) * (1.0 + self.alpha * k) / (k * k)
        grad[self.active] = du_dk * dk_dq
        return grad

    def contains(self, q: NDArray[np.float64]) -> bool:
        """True inside the buffer box (K <= 0)."""
        return float(np.abs(self.normalised_offset(q)).max()) <= 1.0


class AttractiveWell:
    """U_att = kappa / 2 ||q - q_f||^2 (eq. 5.9)."""

    def __init__(self, goal: NDArray[np.float64], kappa: float = 1.0) -> None:
        if not kappa > 0.0:
            raise IkError("attractive gain kappa must be > 0", kappa=kappa)
        self.goal = np.asarray(goal, dtype=float).copy()
        self.kappa = float(kappa)

    def potential(self, q: NDArray[np.float64]) -> float:
        d = np.asarray(q, dtype=float) - self.goal
        return 0.5 * self.kappa * float(d @ d)

    def gradient(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(self.kappa * (np.asarray(q, dtype=float) - self.goal), dtype=float)


class GlobalPotential:
    """U_global = U_att + sum_j U_rep^{s_j} (eq. 5.10); ``repulsion_scale`` anneals the repulsions."""

    def __init__(self, well: AttractiveWell, repulsions: Sequence[SuperquadricRepulsion]) -> None:
        self.well = well
        self.repulsions = list(repulsions)
        self.repulsion_scale = 1.0

    def potential(self, q: NDArray[np.float64]) -> float:
        return self.well.potential(q) + self.repulsion_scale * sum(r.potential(q) for r in self.repulsions)

    def repulsive_gradients(self, q: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        return [self.repulsion_scale * r.gradient(q) for r in self.repulsions]

    def gradient(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.well.gradient(q) + sum(self.repulsive_gradients(q), np.zeros_like(self.well.goal))

    def inside_any(self, q: NDArray[np.float64]) -> bool:
        return any(r.contains(q) for r in self.repulsions)


@dataclass
class ApfPath:
    """Joint path of one planning query (rows: q_0 = start ... q_K = goal) and how it was found."""

    points: NDArray[np.float64]
    reached: bool
    iterations: int
    stalls: int = 0
    tangential_escapes: int = 0
    gain_reductions: int = 0
    forced: bool = False
    ignored_obstacles: int = 0
    min_pseudo_distance: float = float("inf")
    notes: list[str] = field(default_factory=list)

    @property
    def length_rad(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum()) if len(self.points) > 1 else 0.0


@dataclass
class ApfSettings:
    """Planner settings (rad, dimensionless gains)."""

    kappa: float = 1.0
    eta: float = 0.5
    max_step_rad: float = 0.02
    tolerance_rad: float = 1e-4
    max_iterations: int = 3000
    stall_window: int = 10
    stall_progress: float = 0.02
    escape_steps: int = 150
    annealing_factor: float = 0.25

    def validate(self) -> None:
        for key in ("kappa", "eta", "max_step_rad", "tolerance_rad"):
            if not getattr(self, key) > 0.0:
                raise IkError(f"apf setting {key} must be > 0", value=getattr(self, key))
        if not 0.0 < self.annealing_factor < 1.0:
            raise IkError("apf annealing_factor must be in (0, 1)", value=self.annealing_factor)


class ApfPlanner:
    """Gradient-descent planner of flow chart 5.1 with stall detection and escape."""

    def __init__(self, repulsions: Sequence[SuperquadricRepulsion], settings: ApfSettings | None = None) -> None:
        self.repulsions = list(repulsions)
        self.settings = settings or ApfSettings()
        self.settings.validate()

    def plan(self, start: NDArray[np.float64], goal: NDArray[np.float64]) -> ApfPath:
        st = self.settings
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        if start.shape != goal.shape:
            raise IkError("start and goal must have the same length", start=start.shape, goal=goal.shape)
        # an obstacle whose buffer holds the start or the goal cannot be avoided on this segment
        active = [r for r in self.repulsions if not (r.contains(start) or r.contains(goal))]
        potential = GlobalPotential(AttractiveWell(goal, st.kappa), active)
        path = ApfPath(np.empty((0, start.size)), False, 0, ignored_obstacles=len(self.repulsions) - len(active))
        points = [start.copy()]
        q = start.copy()
        window_start = 0
        escape_left, previous_escape = 0, None
        for iteration in range(1, st.max_iterations + 1):
            distance = float(np.linalg.norm(q - goal))
            if distance < st.tolerance_rad:
                path.reached = True
                break
            if escape_left > 0 and self._segment_hits_buffer(potential, q, goal):
                step = self._escape_step(potential, q, goal, previous_escape)
                previous_escape = step
                escape_left -= 1
            else:
                escape_left, previous_escape = 0, None
                step = -st.eta * potential.gradient(q)
            norm = float(np.linalg.norm(step))
            if norm > st.max_step_rad:
                step *= st.max_step_rad / norm
            for _ in range(30):  # the buffer is a wall: never step into it
                if not potential.inside_any(q + step):
                    break
                step *= 0.5
            q = q + step
            points.append(q.copy())
            for r in active:
                if r.lower_bound(q) < path.min_pseudo_distance:
                    path.min_pseudo_distance = min(path.min_pseudo_distance, r.pseudo_distance(q).k)
            if iteration - window_start >= st.stall_window:
                old = float(np.linalg.norm(points[window_start] - goal))
                now = float(np.linalg.norm(q - goal))
                window_start = iteration
                if old - now < st.stall_progress * old and escape_left == 0:
                    path.stalls += 1
                    if self._blocked(potential, q, goal) and self._segment_hits_buffer(potential, q, goal):
                        # an obstacle stands between q and the goal: go round it
                        escape_left = st.escape_steps
                        path.tangential_escapes += 1
                    else:
                        # the equilibrium sits off the goal (repulsions acting at the goal): anneal them
                        potential.repulsion_scale *= st.annealing_factor
                        path.gain_reductions += 1
        path.iterations = iteration
        if not path.reached:
            path.forced = True
            remaining = float(np.linalg.norm(goal - q))
            count = max(1, int(np.ceil(remaining / st.max_step_rad)))
            points.extend(q + (goal - q) * (i / count) for i in range(1, count + 1))
            path.notes.append(f"straight finish over {remaining:.3g} rad after {st.max_iterations} iterations")
        points[-1] = goal.copy()
        path.points = np.array(points)
        return path

    @staticmethod
    def _segment_hits_buffer(potential: GlobalPotential, q: NDArray[np.float64], goal: NDArray[np.float64],
                             samples: int = 64) -> bool:
        """The straight way to the goal crosses a buffer box."""
        return any(potential.inside_any(q + s * (goal - q)) for s in np.linspace(0.0, 1.0, samples)[1:])

    @staticmethod
    def _blocked(potential: GlobalPotential, q: NDArray[np.float64], goal: NDArray[np.float64]) -> bool:
        """The repulsive force opposes the way to the goal."""
        force = -sum(potential.repulsive_gradients(q), np.zeros_like(q))
        return float(force @ (goal - q)) < 0.0

    @staticmethod
    def _escape_step(potential: GlobalPotential, q: NDArray[np.float64], goal: NDArray[np.float64],
                     previous: NDArray[np.float64] | None) -> NDArray[np.float64]:
        """Move along the isopotential surface of the strongest repulsion, towards the goal, on one side."""
        gradients = potential.repulsive_gradients(q)
        if not gradients:
            return goal - q
        index = int(np.argmax([float(np.linalg.norm(g)) for g in gradients]))
        strongest, active = gradients[index], potential.repulsions[index].active
        normal_norm = float(np.linalg.norm(strongest))
        attract = goal - q
        if normal_norm == 0.0:
            return attract
        normal = strongest / normal_norm
        tangent = attract - (attract @ normal) * normal
        tangent[~active] = 0.0  # free joints do not lead round an obstacle that spans them
        if float(np.linalg.norm(tangent)) < 1e-9 * max(1.0, float(np.linalg.norm(attract))):
            # goal straight behind the obstacle: the active axis most orthogonal to the normal (deterministic)
            candidates = np.flatnonzero(active)
            axis = np.eye(q.size)[candidates[int(np.argmin(np.abs(normal[candidates])))]]
            tangent = axis - (axis @ normal) * normal
        if previous is not None and float(tangent @ previous) < 0.0:
            tangent = -tangent  # keep going round on the side the escape started
        return tangent / float(np.linalg.norm(tangent)) * max(float(np.linalg.norm(attract)), 1e-6)
