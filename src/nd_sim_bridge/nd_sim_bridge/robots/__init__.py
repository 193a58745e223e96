"""The project's robot descriptions (URDF), shared by the simulator and the kinematic models."""

from __future__ import annotations

import os
from pathlib import Path

from nd_common.errors import ConfigError

ROBOTS_DIR = Path(__file__).parent


def resolve_urdf(value: str, key: str = "robot.urdf") -> Path:
    """A URDF path: absolute, relative to the working directory, or relative to this directory
    (e.g. ``three_link/three_link.urdf``). ``key`` names the parameter in the error."""
    path = Path(os.path.expandvars(os.path.expanduser(value)))
    if not path.is_file() and not path.is_absolute():
        path = ROBOTS_DIR / value
    if not value or not path.is_file():
        raise ConfigError(key, "URDF file not found", path=str(path))
    return path
