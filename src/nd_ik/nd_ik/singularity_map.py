"""Singularity map (thesis future work 1): singular configurations of a task stack, found numerically.

The APF of chapter 5 needs the singular configurations a priori; this scans a joint-space region for
the minima of sigma_min(J(q)) instead:

1. *Free joints*: joints whose motion never changes the singular values of J (for a task in the
   robot's base frame, the first joint of the planar arm: J(q) = R(q1) J'(q2, q3)) are found from
   random samples and left out of the scan; the APF's buffer spans them (width inf).
2. *Scan*: a grid over the remaining joints (up to ``grid_max_dims`` of them) or random starts.
3. *Refine*: each grid minimum (or start) is polished by a derivative-free pattern search on
   sigma_min (non-smooth where singular values cross), down to ``refine_tol_rad``.
4. *Keep* minima with sigma_min < ``threshold``; a joint along which sigma_min stays below the
   threshold over the whole region is *locally free* (q3 of the square arm task: singular for every q3
   at q2 = n pi).
5. *Cluster*: minima closer than ``cluster_radius_rad`` in the non-free joints (angles wrapped) are one
   singular configuration.

For the three-link arm this returns q2 = 0 and q2 = pi (q1, q3 free) for the square task [x, y, theta],
and (q2, q3) in {0, pi}^2 (q1 free) for the redundant [x, y] task: the collinear arm.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_ik.apf import SuperquadricRepulsion, wrap
from nd_ik.errors import IkError
from nd_ik.tasks import TaskStack
from nd_model.robot_model import RobotModel


@dataclass
class SingularConfiguration:
    """One singular configuration: its joint values (rad), which joints it does not depend on, sigma_min."""

    center: NDArray[np.float64]
    free: NDArray[np.bool_]
    sigma_min: float

    def repulsion(self, width_rad: float | NDArray[np.float64], **params: Any) -> SuperquadricRepulsion:
        """Superquadric potential on this configuration (``params``: SuperquadricRepulsion's keyword
        arguments); the buffer spans the free joints."""
        widths = np.broadcast_to(np.asarray(width_rad, dtype=float), self.center.shape).copy()
        widths[self.free] = np.inf
        return SuperquadricRepulsion(self.center, widths, **params)

    def distance(self, q: NDArray[np.float64]) -> float:
        """Wrapped joint-space distance over the joints the singularity depends on."""
        d = wrap(np.asarray(q, dtype=float) - self.center)
        return float(np.linalg.norm(d[~self.free]))


class SingularityMapper:
    """sigma_min(J) of a task stack and the search for its zeros."""

    def __init__(self, robot: RobotModel, stack: TaskStack) -> None:
        self.robot = robot
        self.stack = stack
        self._data = robot.model.createData()
        self.evaluations = 0

    def singular_values(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        self.evaluations += 1
        return np.asarray(np.linalg.svd(self.stack.jacobian(self.robot.configuration(q, data=self._data)), compute_uv=False),
                          dtype=float)

    def sigma_min(self, q: NDArray[np.float64]) -> float:
        return float(self.singular_values(q)[-1])

    def free_joints(self, lower: NDArray[np.float64], upper: NDArray[np.float64], samples: int = 12, rtol: float = 1e-9,
                    seed: int = 0) -> NDArray[np.bool_]:
        """Joints whose motion leaves all singular values of J unchanged at random samples of the region."""
        rng = np.random.default_rng(seed)
        free = np.ones(self.robot.n_joints, dtype=bool)
        for _ in range(samples):
            q = rng.uniform(lower, upper)
            reference = self.singular_values(q)
            for j in np.flatnonzero(free):
                moved = q.copy()
                moved[j] = rng.uniform(lower[j], upper[j])
                if not np.allclose(self.singular_values(moved), reference, rtol=rtol, atol=rtol * reference[0]):
                    free[j] = False
        return free

    def refine(self, q: NDArray[np.float64], joints: NDArray[np.intp], step_rad: float,
               tol_rad: float) -> tuple[NDArray[np.float64], float]:
        """Pattern search on sigma_min over ``joints``, halving the step until it is below tol_rad."""
        q = np.asarray(q, dtype=float).copy()
        best = self.sigma_min(q)
        step = step_rad
        while step > tol_rad:
            improved = False
            for j, sign in itertools.product(joints, (1.0, -1.0)):
                trial = q.copy()
                trial[j] += sign * step
                value = self.sigma_min(trial)
                if value < best:
                    q, best, improved = trial, value, True
            if not improved:
                step *= 0.5
        return q, best


def _grid_minima(values: NDArray[np.float64], periodic: Sequence[bool]) -> list[tuple[int, ...]]:
    """Indices of grid points not larger than any neighbour (diagonals included, periodic axes wrap)."""
    minima = []
    shape = values.shape
    offsets = [o for o in itertools.product((-1, 0, 1), repeat=values.ndim) if any(o)]
    for index in itertools.product(*(range(s) for s in shape)):
        value = values[index]
        is_min = True
        for offset in offsets:
            neighbour = []
            for axis, (i, o) in enumerate(zip(index, offset, strict=True)):
                k = i + o
                if periodic[axis]:
                    k %= shape[axis]
                elif not 0 <= k < shape[axis]:
                    break
                neighbour.append(k)
            else:
                if values[tuple(neighbour)] < value:
                    is_min = False
                    break
        if is_min:
            minima.append(index)
    return minima


def singularity_map(robot: RobotModel, stack: TaskStack, lower: NDArray[np.float64] | None = None,
                    upper: NDArray[np.float64] | None = None,
                    *, resolution: int = 24, threshold: float = 1e-4, cluster_radius_rad: float = 0.3,
                    refine_tol_rad: float = 1e-7, grid_max_dims: int = 3, random_starts: int = 200,
                    seed: int = 0) -> list[SingularConfiguration]:
    """Singular configurations of ``stack`` in the box [lower, upper] (default: [-pi, pi) per joint)."""
    n = robot.n_joints
    lower = np.full(n, -np.pi) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(n, np.pi) if upper is None else np.asarray(upper, dtype=float)
    if lower.shape != (n,) or upper.shape != (n,) or np.any(upper <= lower):
        raise IkError("singularity map region must be lower < upper, one value per joint", lower=lower, upper=upper)
    if resolution < 3:
        raise IkError("singularity map resolution must be >= 3", resolution=resolution)
    mapper = SingularityMapper(robot, stack)
    free_global = mapper.free_joints(lower, upper, seed=seed)
    scan = np.flatnonzero(~free_global)
    middle = 0.5 * (lower + upper)
    if scan.size == 0:
        raise IkError("no joint changes the singular values of this task; nothing to map")
    periodic = [bool(upper[j] - lower[j] >= 2 * np.pi - 1e-9) for j in scan]
    spacing = (upper[scan] - lower[scan]) / np.where(periodic, resolution, resolution - 1)
    starts = []
    if scan.size <= grid_max_dims:
        axes = [lower[j] + spacing[i] * np.arange(resolution) for i, j in enumerate(scan)]
        values = np.empty((resolution,) * scan.size)
        for index in itertools.product(range(resolution), repeat=scan.size):
            q = middle.copy()
            q[scan] = [axes[i][k] for i, k in enumerate(index)]
            values[index] = mapper.sigma_min(q)
        for index in _grid_minima(values, periodic):
            q = middle.copy()
            q[scan] = [axes[i][k] for i, k in enumerate(index)]
            starts.append(q)
    else:
        rng = np.random.default_rng(seed)
        for _ in range(random_starts):
            q = middle.copy()
            q[scan] = rng.uniform(lower[scan], upper[scan])
            starts.append(q)
    found: list[SingularConfiguration] = []
    probes = np.linspace(0.0, 1.0, 7)
    for start in starts:
        q, value = mapper.refine(start, scan, float(spacing.max()), refine_tol_rad)
        if value >= threshold:
            continue
        q[scan] = np.where(periodic, wrap(q[scan]), q[scan])
        free = free_global.copy()
        for j in scan:
            moved = [q.copy() for _ in probes]
            for m, p in zip(moved, probes, strict=True):
                m[j] = lower[j] + p * (upper[j] - lower[j])
            if all(mapper.sigma_min(m) < threshold for m in moved):
                free[j] = True
        candidate = SingularConfiguration(q, free, value)
        duplicate = next((s for s in found if np.array_equal(s.free, free) and s.distance(q) < cluster_radius_rad), None)
        if duplicate is None:
            found.append(candidate)
        elif value < duplicate.sigma_min:
            duplicate.center, duplicate.sigma_min = q, value
    for s in found:  # free joints carry no information: report them at the region's middle
        s.center = np.where(s.free, middle, s.center)
    return found
