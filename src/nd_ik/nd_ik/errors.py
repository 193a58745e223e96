"""The IK subsystem's error type (inverses, M-ZNN, CLIK, APF, singularity map, via-point planner)."""

from __future__ import annotations

from nd_common.errors import NdError


class IkError(NdError):
    """A bad IK parameter or input (names the parameter and value), or an IK failure with context."""
