"""The project's robot descriptions (URDF), shared by the simulator and the kinematic models."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from nd_common.errors import ConfigError

ROBOTS_DIR = Path(__file__).parent
#: The planar three-link arm of chapters 5-7 (see three_link/README.md).
THREE_LINK_URDF = ROBOTS_DIR / "three_link" / "three_link.urdf"


def resolve_urdf(value: str, key: str = "robot.urdf") -> Path:
    """A URDF path: absolute, relative to the working directory, or relative to this directory
    (e.g. ``three_link/three_link.urdf``). ``key`` names the parameter in the error."""
    path = Path(os.path.expandvars(os.path.expanduser(value)))
    if not path.is_file() and not path.is_absolute():
        path = ROBOTS_DIR / value
    if not value or not path.is_file():
        raise ConfigError(key, "URDF file not found", path=str(path))
    return path


@dataclass(frozen=True)
class UrdfNames:
    """The names a configuration may refer to: movable joints and links (read without a simulator)."""

    joints: tuple[str, ...]
    links: tuple[str, ...]


def urdf_names(path: Path, key: str = "robot.urdf") -> UrdfNames:
    """Movable joints (not fixed) and links of a URDF; ``key`` names the parameter in the error."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as error:
        raise ConfigError(key, f"not a readable URDF: {error}", path=str(path)) from error
    joints = tuple(j.get("name", "") for j in root.iter("joint") if j.get("type") not in ("fixed", None))
    links = tuple(link.get("name", "") for link in root.iter("link"))
    return UrdfNames(joints, links)
