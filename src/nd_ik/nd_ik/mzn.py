"""The modified Zhang neural network (M-ZNN, thesis ch. 6): a continuous-time DLS inverse.

The state X(t) (N x M) tracks A^dagger = A^T (A A^T + lambda^2 I)^-1 of a time-varying A (M x N):

    E = X M - A^T                                          # eq. 6.15
    Xdot M = Adot^T - gamma F(X M - A^T) - X G              # eq. 6.19
    M = A A^T + lambda^2 I,   G = Adot A^T + A Adot^T = dM/dt

With E -> 0 the error obeys Edot = -gamma F(E) (eq. 6.31), so X converges to A^dagger from any
X(0) (Theorem 5.1). Two equivalent right-hand sides are provided:

* ``rate`` (matrix form): solve Xdot M = R with one LU of the M x M matrix M; this *is* the
  mixed-product property of eq. 8.6, (M^T kron I)^-1 = M^-T kron I, so the NM x NM Kronecker
  matrix is never formed;
* ``rate_kronecker`` (eq. 6.36, vectorised): (M^T kron I_N) vec(Xdot) = -gamma F((M^T kron I_N)
  vec(X) - vec(A^T)) - (G^T kron I_N) vec(X) + vec(Adot^T), solved naively as an NM x NM system.
  The thesis prints a stray kron in front of vec(X) inside F; it is a product.

Stiffness. Linearised about E = 0 the X-dynamics are dXdot = -dX (gamma f'(0) I + G M^-1); the
eigenvalues of G M^-1 (real: it is similar to M^-1/2 G M^-1/2) grow like ||G|| / lambda^2 when A
is near-singular (DESIGN 7), more precisely like ||Adot|| / lambda along the singular direction.
RK4 is stable for a real eigenvalue mu only while h |mu| <= 2.785, so a fixed 1 ms step limits
gamma and lambda; ``linearised_rates`` gives the numbers and CLIK guards against divergence.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from nd_ik.errors import IkError
from nd_ik.inverses import InverseProvider, damped_gram, dls_inverse

#: Real-axis stability limit of classical RK4: |h mu| <= 2.785 for a real eigenvalue mu < 0.
RK4_REAL_STABILITY = 2.785
#: fused: ``rate``, ``step`` and ``residual`` by the numba kernels of ``nd_ik.mzn_kernels``; numpy: the
#: numpy code of this module (the reference the kernels are tested against).
KERNELS = ("fused", "numpy")


def power_sigmoid(e: NDArray[np.float64], p: int = 3, zeta: float = 4.0) -> NDArray[np.float64]:
    """Elementwise power-sigmoid activation F (eq. 6.12 with DESIGN 7's fix of the |e| < 1 branch):

    f(e) = e^p for |e| >= 1, else (1+exp(-zeta))/(1-exp(-zeta)) * (1-exp(-zeta e))/(1+exp(-zeta e))
         = tanh(zeta e / 2) / tanh(zeta / 2);   odd, increasing, continuous at |e| = 1.
    """
    e = np.asarray(e, dtype=float)
    out = np.tanh((0.5 * zeta) * e)
    out *= 1.0 / np.tanh(0.5 * zeta)
    big = np.abs(e) >= 1.0
    if big.any():
        out[big] = e[big] ** p
    return out


def power_sigmoid_slope_at_zero(zeta: float) -> float:
    """f'(0) = zeta / (2 tanh(zeta / 2)): the linear gain of F near convergence."""
    return float(0.5 * zeta / np.tanh(0.5 * zeta))


def _vec(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
    """Column-stacking vec (eq. 6.37)."""
    return np.asarray(matrix).reshape(-1, order="F")


def _unvec(vector: NDArray[np.float64], rows: int, cols: int) -> NDArray[np.float64]:
    return np.asarray(vector).reshape(rows, cols, order="F")


class MZnn(InverseProvider):
    """M-ZNN neuro-dynamics (eq. 6.19) with RK4 integration; an inverse provider whose X is a state."""

    name = "mzn"
    is_dynamic = True

    def __init__(self, gamma: float = 10.0, damping: float = 0.05, p: int = 3, zeta: float = 4.0,
                 kernel: str = "fused") -> None:
        if not gamma > 0.0:
            raise IkError("mzn gamma must be > 0", gamma=gamma)
        if not damping > 0.0:
            raise IkError("mzn damping (lambda) must be > 0", damping=damping)
        if int(p) != p or p < 3 or p % 2 == 0:
            raise IkError("mzn power p must be an odd integer >= 3", p=p)
        if not zeta >= 2.0:
            raise IkError("mzn zeta must be >= 2", zeta=zeta)
        if kernel not in KERNELS:
            raise IkError("unknown mzn kernel", kernel=kernel, known=KERNELS)
        self.kernel = kernel
        self._kernels = None
        if kernel == "fused":
            from nd_ik import mzn_kernels  # numba: compiled once, then loaded from its on-disk cache

            mzn_kernels.warm_up()
            self._kernels = mzn_kernels
        self.gamma = float(gamma)
        self.damping = float(damping)
        self.p = int(p)
        self.zeta = float(zeta)

    def describe(self) -> dict[str, float | str]:
        return {"kind": self.name, "gamma": self.gamma, "damping": self.damping, "p": self.p, "zeta": self.zeta,
                "kernel": self.kernel}

    # --- the pieces of eq. 6.19 -------------------------------------------------------------
    def damped_gram(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """M = A A^T + lambda^2 I."""
        return damped_gram(a, self.damping)

    @staticmethod
    def gram_rate(a: NDArray[np.float64], a_dot: NDArray[np.float64]) -> NDArray[np.float64]:
        """G = Adot A^T + A Adot^T (= dM/dt)."""
        g = a_dot @ a.T
        return g + g.T

    def error(self, x: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray[np.float64]:
        """E = X M - A^T (eq. 6.15)."""
        return x @ self.damped_gram(a) - a.T

    def residual(self, x: NDArray[np.float64], a: NDArray[np.float64]) -> float:
        """||X M - A^T||_F, published on /nd_ik/mzn_residual."""
        if self._kernels is not None:
            residual: float = self._kernels.residual(np.ascontiguousarray(x), np.ascontiguousarray(a), self.damping)
            return residual
        return float(np.linalg.norm(self.error(x, a)))

    def activation(self, e: NDArray[np.float64]) -> NDArray[np.float64]:
        return power_sigmoid(e, self.p, self.zeta)

    def inverse(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        """The direct DLS inverse A^dagger (eq. 6.8): warm start X(0) and divergence reset."""
        return dls_inverse(jacobian, self.damping)

    warm_start = inverse

    def rate(self, x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Xdot from eq. 6.19, matrix form: one LU solve with the M x M matrix M (eq. 8.6)."""
        if self._kernels is not None:  # C order: the layout the kernels were compiled for (no copy if it is)
            fused: NDArray[np.float64] = self._kernels.rate(
                np.ascontiguousarray(x), np.ascontiguousarray(a), np.ascontiguousarray(a_dot), self.gamma, self.damping,
                self.p, self.zeta)
            return fused
        m = self.damped_gram(a)
        return np.asarray(np.linalg.solve(m, self._rhs(x, a, a_dot, m).T).T,
                          dtype=float)  # Xdot M = rhs <=> M Xdot^T = rhs^T (M symmetric)

    def _rhs(self, x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64],
             m: NDArray[np.float64]) -> NDArray[np.float64]:
        """Adot^T - gamma F(X M - A^T) - X G: the right-hand side of eq. 6.19."""
        return a_dot.T - self.gamma * self.activation(x @ m - a.T) - x @ self.gram_rate(a, a_dot)

    def inverse_rate(self, x: NDArray[np.float64], jacobian: NDArray[np.float64],
                     jacobian_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.rate(x, jacobian, jacobian_rate)

    def rate_kronecker(self, x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Xdot from the vectorised eq. 6.36, solving the NM x NM Kronecker system naively."""
        n_joints, n_rows = x.shape
        eye = np.eye(n_joints)
        kron_m = np.kron(self.damped_gram(a).T, eye)
        kron_g = np.kron(self.gram_rate(a, a_dot).T, eye)
        vec_x = _vec(x)
        rhs = -self.gamma * self.activation(kron_m @ vec_x - _vec(a.T)) - kron_g @ vec_x + _vec(a_dot.T)
        return _unvec(np.linalg.solve(kron_m, rhs), n_joints, n_rows)

    # --- integration ------------------------------------------------------------------------
    def step(self, x: NDArray[np.float64], jacobian_at: Callable[[float], tuple[NDArray[np.float64], NDArray[np.float64]]],
             dt_s: float) -> NDArray[np.float64]:
        """One classical RK4 step of eq. 6.19; ``jacobian_at(s)`` gives (A, Adot) at s in [0, dt].

        Three M x M factorisations (s = 0, dt/2, dt; the two midpoint stages share one) and four
        right-hand sides; never an NM x NM matrix.
        """
        a0, ad0 = jacobian_at(0.0)
        am, adm = jacobian_at(0.5 * dt_s)
        a1, ad1 = jacobian_at(dt_s)
        if self._kernels is not None:
            c = np.ascontiguousarray
            fused: NDArray[np.float64] = self._kernels.rk4_step(
                c(x), c(a0), c(ad0), c(am), c(adm), c(a1), c(ad1), float(dt_s), self.gamma, self.damping, self.p, self.zeta)
            return fused
        m0, mm, m1 = self.damped_gram(a0), self.damped_gram(am), self.damped_gram(a1)
        mm_inv = np.linalg.inv(mm)
        k1 = np.linalg.solve(m0, self._rhs(x, a0, ad0, m0).T).T
        k2 = self._rhs(x + 0.5 * dt_s * k1, am, adm, mm) @ mm_inv
        k3 = self._rhs(x + 0.5 * dt_s * k2, am, adm, mm) @ mm_inv
        k4 = np.linalg.solve(m1, self._rhs(x + dt_s * k3, a1, ad1, m1).T).T
        return x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def step_linear(self, x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64], dt_s: float,
                    factorise_once: bool = False) -> NDArray[np.float64]:
        """RK4 step with a first-order hold A(s) = A + s Adot (only J and dJ/dt at one sample known).

        M(s) = A A^T + lambda^2 I + s G_0 + s^2 Adot Adot^T and G(s) = G_0 + 2 s Adot Adot^T follow from
        three products computed once; ``factorise_once`` inverts M(dt/2) once for all four stages.
        Less accurate than ``step`` near singularities: the hold misses (dt^2 / 2) Addot per step,
        an error in E that X = A^dagger + E M^-1 amplifies by up to 1 / lambda^2 (README, accuracy
        table); CLIK therefore integrates X with the stage Jacobians J(q_stage).
        """
        p0 = self.damped_gram(a)
        p1 = a_dot @ a.T
        g0 = p1 + p1.T
        p2 = a_dot @ a_dot.T
        a_t, a_dot_t = a.T, a_dot.T
        gamma = self.gamma
        inverse = np.linalg.inv(p0 + 0.5 * dt_s * g0 + 0.25 * dt_s * dt_s * p2) if factorise_once else None

        def rate(xs: NDArray[np.float64], s: float) -> NDArray[np.float64]:
            m = p0 + s * g0 + (s * s) * p2
            rhs = a_dot_t - gamma * self.activation(xs @ m - (a_t + s * a_dot_t)) - xs @ (g0 + (2.0 * s) * p2)
            return rhs @ inverse if inverse is not None else np.asarray(np.linalg.solve(m, rhs.T).T, dtype=float)

        half = 0.5 * dt_s
        k1 = rate(x, 0.0)
        k2 = rate(x + half * k1, half)
        k3 = rate(x + half * k2, half)
        k4 = rate(x + dt_s * k3, dt_s)
        return x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def linearised_rates(self, a: NDArray[np.float64], a_dot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Eigenvalues mu of the X-dynamics linearised at E = 0: mu = -(gamma f'(0) + g_i),
        g_i the (real) eigenvalues of G M^-1. RK4 at step h is stable while h |mu| <= 2.785."""
        m = self.damped_gram(a)
        w, v = np.linalg.eigh(m)
        m_inv_sqrt = (v / np.sqrt(w)) @ v.T
        g = np.linalg.eigvalsh(m_inv_sqrt @ self.gram_rate(a, a_dot) @ m_inv_sqrt)
        return -(self.gamma * power_sigmoid_slope_at_zero(self.zeta) + g)

    def max_stable_step(self, a: NDArray[np.float64], a_dot: NDArray[np.float64]) -> float:
        """Largest RK4 step (s) that keeps every linearised mode stable at this (A, Adot)."""
        rates = self.linearised_rates(a, a_dot)
        stiff = -rates[rates < 0.0]
        return float(RK4_REAL_STABILITY / stiff.max()) if stiff.size else float("inf")


def diverged(x: NDArray[np.float64], a: NDArray[np.float64], mzn: InverseProvider, bound_relative: float) -> tuple[bool, float]:
    """Divergence test of the M-ZNN state: non-finite X, or ||X M - A^T||_F > bound * ||A^T||_F.

    Returns (diverged, residual). ``bound_relative`` = 0.5 means X is off by half the scale of A^T;
    a converged M-ZNN runs at 1e-6..1e-3 of it.
    """
    if not np.all(np.isfinite(x)):
        return True, float("inf")
    residual = mzn.residual(x, a)
    scale = max(float(np.linalg.norm(a)), 1e-12)
    return (not np.isfinite(residual)) or residual > bound_relative * scale, residual
