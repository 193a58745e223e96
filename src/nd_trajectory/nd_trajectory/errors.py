"""The trajectory subsystem's error type."""

from __future__ import annotations

from nd_common.errors import NdError


class TrajectoryError(NdError):
    """The DNN trajectory generator failed (calibration did not converge, a network file is bad...)."""
