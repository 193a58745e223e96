"""Jacobian inverses for CLIK (eq. 2.9): the static baselines and the interface the M-ZNN implements.

An *inverse provider* maps the task Jacobian A = J(q) (M x N) to the N x M matrix X that CLIK
multiplies with the task rate. Static providers compute X from A at every call; the M-ZNN is
*dynamic*: X is a state integrated jointly with q (``is_dynamic``), see ``nd_ik.mzn``.

Every provider also gives ``inverse_rate``: dX/dt along (A, dA/dt), which CLIK needs for the
joint acceleration reference. For the damped inverse X = A^T M^-1 with M = A A^T + lambda^2 I,
differentiating X M = A^T gives (the same identity as the thesis's eq. 6.27-6.28)

    dX/dt = (dA^T/dt - X dM/dt) M^-1,   dM/dt = dA A^T + A dA^T + d(lambda^2)/dt I.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from nd_ik.errors import IkError


def damped_gram(jacobian: NDArray[np.float64], damping: float) -> NDArray[np.float64]:
    """M = A A^T + lambda^2 I, the damped Gram matrix of eq. 6.8 and 6.15."""
    m = jacobian @ jacobian.T
    m.flat[:: m.shape[0] + 1] += damping * damping
    return m


def conditioning(jacobian: NDArray[np.float64]) -> tuple[float, float]:
    """(cond(J) = sigma_max / sigma_min, inf at a singularity; sigma_min) from one SVD."""
    singular_values = np.linalg.svd(jacobian, compute_uv=False)
    sigma_min = float(singular_values[-1])
    return (float(singular_values[0] / sigma_min) if sigma_min > 0.0 else float("inf")), sigma_min


def dls_inverse(jacobian: NDArray[np.float64], damping: float) -> NDArray[np.float64]:
    """Damped-least-squares inverse A^T (A A^T + lambda^2 I)^-1 (eq. 6.8), by one M x M solve."""
    a = np.asarray(jacobian, dtype=float)
    return np.linalg.solve(damped_gram(a, damping), a).T  # M symmetric: (M^-1 A)^T = A^T M^-1


def dls_residual(x: NDArray[np.float64], jacobian: NDArray[np.float64], damping: float) -> float:
    """||X (A A^T + lambda^2 I) - A^T||_F: the M-ZNN error E of eq. 6.15 (0 for the exact DLS inverse)."""
    a = np.asarray(jacobian, dtype=float)
    return float(np.linalg.norm(x @ damped_gram(a, damping) - a.T))


class InverseProvider:
    """Interface CLIK calls. ``damping`` is the lambda of the provider's own formula (0: undamped)."""

    name = "inverse_provider"
    is_dynamic = False
    damping = 0.0

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        """X(A) for static providers; for dynamic ones the direct value X would converge to."""
        raise NotImplementedError

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        """dX/dt: the exact derivative of the formula (static) or the neuro-dynamics (dynamic)."""
        raise NotImplementedError

    def residual(self, x: NDArray[np.float64], jacobian: NDArray[np.float64]) -> float:
        """||X (A A^T + lambda^2 I) - A^T||_F, the M-ZNN error (eq. 6.15) of the provider's formula."""
        return dls_residual(x, jacobian, self.damping)

    def describe(self) -> dict[str, float | str]:
        return {"kind": self.name, "damping": self.damping}


class WeightedInverse(InverseProvider):
    """A weighted inverse from any provider: X = W^-1/2 base(A W^-1/2).

    It minimises q'^T W q' among the solutions of the (damped) task equation, so heavily weighted
    joints barely move (a humanoid's arms). The base provider, the M-ZNN included, runs unchanged on
    the column-scaled Jacobian A W^-1/2 (and dA/dt W^-1/2: the weights are constant); its state and
    residual live in the scaled coordinates, X~ = W^1/2 X.
    """

    def __init__(self, base: InverseProvider, weights: NDArray[np.float64]) -> None:
        weights = np.asarray(weights, dtype=float)
        if weights.ndim != 1 or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
            raise IkError("joint weights must be finite and positive", weights=weights.tolist())
        self.base = base
        self.name = f"weighted {base.name}"
        self.is_dynamic = base.is_dynamic
        self.damping = base.damping
        self._inv_sqrt = 1.0 / np.sqrt(weights)
        self._sqrt = np.sqrt(weights)

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._inv_sqrt[:, None] * self.base.inverse(jacobian * self._inv_sqrt)

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        scaled = self.base.inverse_rate(self._sqrt[:, None] * x, jacobian * self._inv_sqrt,
                                        jacobian_rate * self._inv_sqrt)
        return self._inv_sqrt[:, None] * scaled

    def residual(self, x: NDArray[np.float64], jacobian: NDArray[np.float64]) -> float:
        return self.base.residual(self._sqrt[:, None] * x, jacobian * self._inv_sqrt)

    def describe(self) -> dict[str, float | str]:
        return {**self.base.describe(), "kind": self.name}


def _damped_rate(x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64], damping: float,
                 damping_sq_rate: float = 0.0) -> NDArray[np.float64]:
    m = damped_gram(a, damping)
    m_dot = a_dot @ a.T + a @ a_dot.T
    if damping_sq_rate:
        m_dot.flat[:: m_dot.shape[0] + 1] += damping_sq_rate
    return np.asarray(np.linalg.solve(m, (a_dot.T - x @ m_dot).T).T, dtype=float)


class ExactInverse(InverseProvider):
    """A^-1 of a square Jacobian (np.linalg.inv); singular A raises IkError with cond(A)."""

    name = "inverse"

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        a = np.asarray(jacobian, dtype=float)
        if a.shape[0] != a.shape[1]:
            raise IkError("the exact inverse needs a square task Jacobian; use pinv, dls or mzn", shape=a.shape)
        try:
            return np.linalg.inv(a)
        except np.linalg.LinAlgError as error:
            raise IkError("task Jacobian is singular", cond=float(np.linalg.cond(a))) from error

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        return -x @ jacobian_rate @ x  # d(A^-1)/dt = -A^-1 dA A^-1


class PseudoInverse(InverseProvider):
    """Moore-Penrose inverse A^+ (eq. 6.2) by SVD (np.linalg.pinv, singular values below rcond dropped)."""

    name = "pinv"

    def __init__(self, rcond: float = 1e-15) -> None:
        self.rcond = float(rcond)

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.linalg.pinv(np.asarray(jacobian, dtype=float), rcond=self.rcond)

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        # right inverse of a full-row-rank A: the damped formula with lambda = 0
        return _damped_rate(x, jacobian, jacobian_rate, 0.0)


class DampedLeastSquares(InverseProvider):
    """Static DLS inverse with a constant damping lambda (eq. 6.8)."""

    name = "dls"

    def __init__(self, damping: float = 0.05) -> None:
        if not damping > 0.0:
            raise IkError("dls damping must be > 0", damping=damping)
        self.damping = float(damping)

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        return dls_inverse(jacobian, self.damping)

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        return _damped_rate(x, jacobian, jacobian_rate, self.damping)


class VariableDamping(InverseProvider):
    """DLS with damping from the smallest singular value (Nakamura-Hanafusa 1986, Chiaverini 1994):

        lambda^2 = lambda_max^2 (1 - (sigma_min / epsilon)^2)   if sigma_min < epsilon,   else 0,

    so far from singularities X is the exact (pseudo-)inverse and the damping rises smoothly to
    lambda_max at a singularity. ``damping`` reports the lambda of the last call.
    """

    name = "variable_dls"

    def __init__(self, max_damping: float = 0.05, epsilon: float = 0.1) -> None:
        if not max_damping > 0.0 or not epsilon > 0.0:
            raise IkError("variable_dls needs max_damping > 0 and epsilon > 0", max_damping=max_damping, epsilon=epsilon)
        self.max_damping = float(max_damping)
        self.epsilon = float(epsilon)
        self.damping = 0.0

    def damping_squared(self, sigma_min: float) -> float:
        if sigma_min >= self.epsilon:
            return 0.0
        return self.max_damping ** 2 * (1.0 - (sigma_min / self.epsilon) ** 2)

    def _sigma(self, a: NDArray[np.float64]) -> tuple[float, np.ndarray, NDArray[np.float64]]:
        u, s, vt = np.linalg.svd(a, full_matrices=False)
        return float(s[-1]), u[:, -1], vt[-1]

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        a = np.asarray(jacobian, dtype=float)
        sigma, _, _ = self._sigma(a)
        lam_sq = self.damping_squared(sigma)
        self.damping = float(np.sqrt(lam_sq))
        if lam_sq == 0.0:
            return np.linalg.pinv(a)
        return dls_inverse(a, self.damping)

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        a = np.asarray(jacobian, dtype=float)
        sigma, u, v = self._sigma(a)
        lam_sq = self.damping_squared(sigma)
        sigma_rate = float(u @ jacobian_rate @ v)  # d sigma_min/dt = u^T dA v (simple singular value)
        lam_sq_rate = -2.0 * self.max_damping ** 2 * sigma * sigma_rate / self.epsilon ** 2 if lam_sq > 0.0 else 0.0
        return _damped_rate(x, a, jacobian_rate, float(np.sqrt(lam_sq)), lam_sq_rate)

    def describe(self) -> dict[str, float | str]:
        return {"kind": self.name, "max_damping": self.max_damping, "epsilon": self.epsilon}
