"""Between two solves of a node running at a divisor of the control rate: the last solution carried
forward at constant acceleration (ROS-free; the IK's joint reference and the trajectory's task
curves use the same formula).

For h the time since the solve:  x(h) = x + x' h + x'' h² / 2,  x'(h) = x' + x'' h,  x''(h) = x''.
Exact for a motion of constant acceleration; otherwise the error is O(h³) in x, O(h²) in x'.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def constant_acceleration(position: NDArray[np.float64], velocity: NDArray[np.float64],
                          acceleration: NDArray[np.float64], h_s: float
                          ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(x + x' h + x'' h²/2, x' + x'' h, x'') at h_s after the sample (x, x', x'')."""
    return (position + h_s * velocity + 0.5 * h_s * h_s * acceleration, velocity + h_s * acceleration,
            acceleration)

