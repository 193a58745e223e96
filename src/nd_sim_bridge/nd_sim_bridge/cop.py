"""The measured centre of pressure (ROS-free): the normal-force-weighted mean of contact points.

On a flat ground the centre of pressure of the contact forces is the measured ZMP:
COP = sum(f_i p_i) / sum(f_i), p_i the contact points on the ground (world frame), f_i their normal
forces. Below a total normal force threshold there is no support to speak of (the feet are in the
air or barely touch): the COP is undefined, and this module says so (None) instead of inventing one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def center_of_pressure(points_m: ArrayLike, normal_forces_n: ArrayLike,
                       min_total_force_n: float) -> NDArray[np.float64] | None:
    """COP (x, y, z, world frame) of the contact ``points_m`` (N, 3) with ``normal_forces_n`` (N,);
    None when the total normal force is not above ``min_total_force_n``."""
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    forces = np.asarray(normal_forces_n, dtype=float).reshape(-1)
    if points.shape[0] != forces.shape[0]:
        raise ValueError(f"{points.shape[0]} contact points but {forces.shape[0]} normal forces")
    total = float(np.sum(forces))
    if not total > min_total_force_n:
        return None
    cop: NDArray[np.float64] = forces @ points / total
    return cop
