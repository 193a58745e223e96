"""Pure-numpy planar n-link arm: closed-form Lagrangian dynamics, used as the plant in tests.

The arm moves in a vertical plane (base y up, gravity -g along base y), every joint turns about
the plane normal, and link i is a rigid body with its centre of mass on the link axis at
``com_m[i]`` from its joint. With absolute link angles theta = U q (theta_k = q_1 + ... + q_k,
U the lower-triangular matrix of ones) the Lagrangian gives, in closed form,

    M(q)       = U^T (B o cos(theta_k - theta_j) + diag(I)) U
    C(q, q')   = U^T (B o sin(theta_k - theta_j) o theta'_j) U       (C q' = Coriolis/centripetal)
    g(q)       = U^T (g0 gamma o cos(theta))

with the constant geometry coefficients B_kj = sum_{i >= max(k, j)} m_i l_ik l_ij and
gamma_k = sum_{i >= k} m_i l_ik, where l_ik = a_k (the length of link k) for k < i and
l_ii = com_i. o is the element-wise product. M' - 2 C is skew-symmetric, as eq. 7.27 needs.

Joint friction (for the model-uncertainty plant) is viscous plus a smoothed Coulomb term:
tau_f = b q' + F_c tanh(q' / v_eps); it opposes the motion: M q'' + C q' + g + tau_f = tau.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRAVITY_M_S2 = 9.81


def _as_vector(values: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    array = np.broadcast_to(np.asarray(values, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array}")
    return array


@dataclass(frozen=True)
class PlanarArm:
    """Planar serial arm with revolute joints about the plane normal (q = 0: stretched along +x)."""

    lengths_m: NDArray[np.float64]
    masses_kg: NDArray[np.float64]
    com_m: NDArray[np.float64]
    inertia_kg_m2: NDArray[np.float64]
    gravity_m_s2: float = GRAVITY_M_S2
    viscous_n_m_s: NDArray[np.float64] | None = None
    coulomb_n_m: NDArray[np.float64] | None = None
    coulomb_velocity_rad_s: float = 0.01
    _b: NDArray[np.float64] = field(init=False, repr=False)
    _gamma: NDArray[np.float64] = field(init=False, repr=False)
    _u: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = len(np.atleast_1d(self.lengths_m))
        for name in ("lengths_m", "masses_kg", "com_m", "inertia_kg_m2"):
            object.__setattr__(self, name, _as_vector(getattr(self, name), n, name))
        object.__setattr__(self, "viscous_n_m_s", _as_vector(
            0.0 if self.viscous_n_m_s is None else self.viscous_n_m_s, n, "viscous_n_m_s"))
        object.__setattr__(self, "coulomb_n_m", _as_vector(
            0.0 if self.coulomb_n_m is None else self.coulomb_n_m, n, "coulomb_n_m"))
        # l[i, k]: lever of link k's angle in the position of link i's centre of mass.
        lever = np.zeros((n, n))
        for i in range(n):
            lever[i, :i] = self.lengths_m[:i]
            lever[i, i] = self.com_m[i]
        b = np.einsum("i,ik,ij->kj", self.masses_kg, lever, lever)
        object.__setattr__(self, "_b", b)
        object.__setattr__(self, "_gamma", self.masses_kg @ lever)
        object.__setattr__(self, "_u", np.tril(np.ones((n, n))))

    @property
    def n_joints(self) -> int:
        return len(self.lengths_m)

    @property
    def total_mass_kg(self) -> float:
        return float(self.masses_kg.sum())

    def link_angles(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.cumsum(q)

    def mass_matrix(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        theta = self.link_angles(q)
        inner = self._b * np.cos(theta[:, None] - theta[None, :]) + np.diag(self.inertia_kg_m2)
        return self._u.T @ inner @ self._u

    def coriolis_matrix(self, q: NDArray[np.float64], qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        """C(q, q') with M' - 2C skew-symmetric (Christoffel form)."""
        theta = self.link_angles(q)
        theta_dot = self._u @ qdot
        inner = self._b * np.sin(theta[:, None] - theta[None, :]) * theta_dot[None, :]
        return self._u.T @ inner @ self._u

    def gravity_torques(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._u.T @ (self.gravity_m_s2 * self._gamma * np.cos(self.link_angles(q)))

    def bias_forces(self, q: NDArray[np.float64], qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        """C(q, q') q' + g(q), without friction (what Pinocchio's nonLinearEffects returns)."""
        theta = self.link_angles(q)
        theta_dot = self._u @ qdot
        centripetal = (self._b * np.sin(theta[:, None] - theta[None, :])) @ (theta_dot * theta_dot)
        return self._u.T @ (centripetal + self.gravity_m_s2 * self._gamma * np.cos(theta))

    def friction_torques(self, qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        viscous, coulomb = self.viscous_n_m_s, self.coulomb_n_m
        assert viscous is not None and coulomb is not None  # __post_init__ sets both
        return viscous * qdot + coulomb * np.tanh(qdot / self.coulomb_velocity_rad_s)

    def forward_dynamics(self, q: NDArray[np.float64], qdot: NDArray[np.float64],
                         tau: NDArray[np.float64]) -> NDArray[np.float64]:
        """q'' = M^-1 (tau - C q' - g - tau_f)."""
        rhs = np.asarray(tau, dtype=float) - self.bias_forces(q, qdot) - self.friction_torques(qdot)
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def inverse_dynamics(self, q: NDArray[np.float64], qdot: NDArray[np.float64],
                         qddot: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.mass_matrix(q) @ qddot + self.bias_forces(q, qdot) + self.friction_torques(qdot)

    def step(self, q: NDArray[np.float64], qdot: NDArray[np.float64], tau: NDArray[np.float64],
             dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """One semi-implicit Euler step with tau held over the step (the scheme PyBullet uses)."""
        qddot = self.forward_dynamics(q, qdot, tau)
        qdot_next = qdot + dt_s * qddot
        return q + dt_s * qdot_next, qdot_next

    def tip_position(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        theta = self.link_angles(q)
        return np.array([self.lengths_m @ np.cos(theta), self.lengths_m @ np.sin(theta)])

    # Perturbed copies (the "true" plant of the model-uncertainty scenario).
    def with_mass_scale(self, scale: float) -> PlanarArm:
        """Every link's mass and inertia times ``scale`` (same shape, denser material)."""
        return replace(self, masses_kg=self.masses_kg * scale, inertia_kg_m2=self.inertia_kg_m2 * scale)

    def with_payload(self, mass_kg: float, link: int = -1, distance_m: float | None = None,
                     inertia_kg_m2: float = 0.0) -> PlanarArm:
        """A rigid payload fixed on ``link`` at ``distance_m`` along it (default: its tip),
        merged into that link's mass, centre of mass and inertia (parallel-axis theorem)."""
        link = link % self.n_joints
        distance = self.lengths_m[link] if distance_m is None else distance_m
        m, c, inertia = self.masses_kg[link], self.com_m[link], self.inertia_kg_m2[link]
        m_new = m + mass_kg
        c_new = (m * c + mass_kg * distance) / m_new
        inertia_new = inertia + m * (c - c_new) ** 2 + inertia_kg_m2 + mass_kg * (distance - c_new) ** 2
        masses, coms, inertias = self.masses_kg.copy(), self.com_m.copy(), self.inertia_kg_m2.copy()
        masses[link], coms[link], inertias[link] = m_new, c_new, inertia_new
        return replace(self, masses_kg=masses, com_m=coms, inertia_kg_m2=inertias)

    def with_joint_friction(self, viscous_n_m_s: ArrayLike, coulomb_n_m: ArrayLike) -> PlanarArm:
        return replace(self, viscous_n_m_s=np.asarray(viscous_n_m_s, dtype=float),
                       coulomb_n_m=np.asarray(coulomb_n_m, dtype=float))


# The three-link arm of src/nd_sim_bridge/.../three_link/three_link.urdf: uniform rods of 3 kg/m,
# radius 0.04 m, I_zz = m (3 r^2 + L^2) / 12 about the centre of mass.
THREE_LINK_LENGTHS_M = (1.0, 0.8, 0.6)
ROD_KG_PER_M = 3.0
ROD_RADIUS_M = 0.04


def three_link_arm() -> PlanarArm:
    """The project's three-link arm with the URDF's figures (no friction)."""
    lengths = np.array(THREE_LINK_LENGTHS_M)
    masses = ROD_KG_PER_M * lengths
    inertia = masses * (3 * ROD_RADIUS_M**2 + lengths**2) / 12.0
    return PlanarArm(lengths_m=lengths, masses_kg=masses, com_m=lengths / 2, inertia_kg_m2=inertia)
