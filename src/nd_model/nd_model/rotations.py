"""Rotation conversions that stay in bounded memory in a 1 kHz loop.

``pin.Quaternion(rotation_matrix)`` (Pinocchio 4.1 / eigenpy) leaks about 80 bytes of native memory
per call: a controller that builds one every 1 kHz tick grows by about 80 kB per simulated second
(measured: the Atlas controller's RSS rose 0.4 MiB per wall-clock minute at 0.1x real time, with
Python's own allocations flat). A quaternion built from its four coefficients does not leak, so the
matrix goes through ``SE3ToXYZQUAT`` instead; the result is bit-identical.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

_ZERO_TRANSLATION = np.zeros(3)


def quaternion_xyzw(rotation: ArrayLike) -> NDArray[np.float64]:
    """The unit quaternion (x, y, z, w) of a 3 x 3 rotation matrix, normalised (Eigen's conversion)."""
    coefficients = pin.SE3ToXYZQUAT(pin.SE3(np.asarray(rotation, dtype=float), _ZERO_TRANSLATION))[3:]
    normalized: NDArray[np.float64] = pin.Quaternion(coefficients).normalized().coeffs()
    return normalized
