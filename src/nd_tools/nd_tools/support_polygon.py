"""The support polygon and a point's margin to it (ROS-free, planar geometry in the ground plane).

The support polygon is the convex hull of the soles of the feet in contact (each sole a rectangle:
the foot link's collision box, read from the URDF). The margin of a point (the measured ZMP) is its
signed distance to the polygon's boundary: positive inside, negative outside.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray


def convex_hull(points: ArrayLike) -> NDArray[np.float64]:
    """The convex hull (M, 2) of planar ``points`` (N, 2), counter-clockwise (Andrew's monotone chain);
    collinear points on an edge are dropped."""
    unique = sorted({(float(x), float(y)) for x, y in np.asarray(points, dtype=float).reshape(-1, 2)})
    if len(unique) <= 2:
        return np.array(unique, dtype=float).reshape(-1, 2)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    upper: list[tuple[float, float]] = []
    for chain, ordered in ((lower, unique), (upper, list(reversed(unique)))):
        for point in ordered:
            while len(chain) >= 2 and cross(chain[-2], chain[-1], point) <= 0.0:
                chain.pop()
            chain.append(point)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _distance_to_segment(point: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    edge = b - a
    length2 = float(edge @ edge)
    s = 0.0 if length2 == 0.0 else float(np.clip((point - a) @ edge / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (a + s * edge)))


def signed_margin(point: ArrayLike, hull: ArrayLike) -> float:
    """Signed distance (m) from ``point`` (x, y) to the boundary of the counter-clockwise convex
    ``hull`` (M, 2): positive inside, negative outside; NaN for an empty hull."""
    p = np.asarray(point, dtype=float)[:2]
    polygon = np.asarray(hull, dtype=float).reshape(-1, 2)
    if not len(polygon):
        return float("nan")
    if len(polygon) == 1:
        return -float(np.linalg.norm(p - polygon[0]))
    edges = list(zip(polygon, np.roll(polygon, -1, axis=0), strict=True))
    distance = min(_distance_to_segment(p, a, b) for a, b in edges)
    if len(polygon) < 3:
        return -distance
    inside = all((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0 for a, b in edges)
    return distance if inside else -distance


def sole_corners(center_xyz: ArrayLike, size_xy: ArrayLike, positions: ArrayLike, rotations: ArrayLike) -> NDArray[np.float64]:
    """World (x, y) of a sole rectangle's four corners, (N, 4, 2), for N poses of its link (``positions``
    (N, 3), ``rotations`` (N, 3, 3)); the rectangle is centred at ``center_xyz`` of the link frame."""
    cx, cy, cz = np.asarray(center_xyz, dtype=float)
    hx, hy = 0.5 * np.asarray(size_xy, dtype=float)
    local = np.array([[cx + sx * hx, cy + sy * hy, cz] for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
    world: NDArray[np.float64] = (np.einsum("nij,kj->nki", np.asarray(rotations, dtype=float), local)
                                  + np.asarray(positions, dtype=float)[:, None, :])
    return world[..., :2]


def sole_box(urdf: str | Path, link: str) -> tuple[tuple[float, float, float], tuple[float, float]] | None:
    """The sole of ``link`` from the URDF: the centre of its collision box's bottom face in the link
    frame and the box's (length, width); None when the link has no box collision (or it is rotated)."""
    root = ET.parse(str(urdf)).getroot()
    for element in root.iter("link"):
        if element.get("name") != link:
            continue
        for collision in element.iter("collision"):
            box = collision.find("geometry/box")
            if box is None:
                continue
            origin = collision.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            if any(abs(v) > 1e-9 for v in rpy):
                continue
            size = [float(v) for v in box.get("size", "0 0 0").split()]
            return (xyz[0], xyz[1], xyz[2] - 0.5 * size[2]), (size[0], size[1])
    return None
