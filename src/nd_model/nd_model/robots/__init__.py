"""The project's robot descriptions (URDF), shared by the simulator and the kinematic models."""

from __future__ import annotations

import os
import re
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from nd_common.errors import ConfigError

ROBOTS_DIR = Path(__file__).parent
#: The planar three-link arm of chapters 5-7 (see three_link/README.md).
THREE_LINK_URDF = ROBOTS_DIR / "three_link" / "three_link.urdf"


PACKAGE_SCHEME = "package://"
_PACKAGE_URI = re.compile(r"package://([^/\"']+)/")


def package_prefixes() -> list[Path]:
    """Install prefixes that ``package://NAME/...`` is looked up in: ``AMENT_PREFIX_PATH`` (a sourced ROS
    workspace), then this Python environment's ``cmeel.prefix``, where pip puts robot-description
    packages such as example-robot-data."""
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix")
    return prefixes


def package_share_dir(name: str) -> Path | None:
    """``<prefix>/share/<name>`` of the first prefix whose ament index (or share folder) has the package."""
    for prefix in package_prefixes():
        share = prefix / "share" / name
        if (prefix / "share" / "ament_index" / "resource_index" / "packages" / name).exists() or \
                (share / "package.xml").is_file():
            return share
    return None


def resolve_package_uri(uri: str, key: str = "robot.urdf") -> Path:
    """The file a ``package://NAME/relative/path`` URI names (ROS's convention); ``key`` names the parameter."""
    name, _, relative = uri[len(PACKAGE_SCHEME):].partition("/")
    share = package_share_dir(name)
    if share is None:
        raise ConfigError(key, f"package {name!r} not found (is it installed?)",
                          searched=[str(p) for p in package_prefixes()])
    return share / relative


def mesh_search_root(urdf: Path) -> Path | None:
    """The ``share`` folder that resolves every ``package://`` mesh of ``urdf`` (PyBullet strips the
    scheme and looks the rest up below its search path); None when the URDF names no package."""
    names = sorted(set(_PACKAGE_URI.findall(urdf.read_text(errors="replace"))))
    roots = set()
    for name in names:
        share = package_share_dir(name)
        if share is None:
            raise ConfigError("robot.urdf", f"the URDF's meshes name package {name!r}, which is not installed",
                              path=str(urdf))
        roots.add(share.parent)
    if len(roots) > 1:
        raise ConfigError("robot.urdf", "the URDF's meshes come from packages in different prefixes",
                          packages=names, path=str(urdf))
    return roots.pop() if roots else None


def resolve_urdf(value: str, key: str = "robot.urdf") -> Path:
    """A URDF path: ``package://NAME/...`` (an installed ROS or pip robot-description package, e.g.
    example-robot-data's Talos), absolute, relative to the working directory, or relative to this
    directory (e.g. ``three_link/three_link.urdf``). ``key`` names the parameter in the error."""
    if value.startswith(PACKAGE_SCHEME):
        path = resolve_package_uri(value, key)
    else:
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
