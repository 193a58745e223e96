"""Networks from a compact table of (name, joint count, hidden size L) rows, with numbered joints
``<name>_0 …``: the controllers of the NAC benchmark and of the kernel tests, which need the shapes of
a robot's networks but not its joint names."""

from __future__ import annotations

from collections.abc import Sequence

from nd_control.nac import NetworkGroup

NetworkRow = tuple[str, int, int]
"""(network name, number of joints, hidden-layer size L)."""
ARM_NETWORKS: tuple[NetworkRow, ...] = (("arm", 3, 10),)
"""The three-link arm: one network."""
ATLAS_NETWORKS: tuple[NetworkRow, ...] = (
    ("left_leg", 6, 8), ("right_leg", 6, 8), ("left_arm", 6, 10), ("right_arm", 6, 10), ("body", 4, 10))
"""Atlas's 28 joints in the five networks of thesis table 8.1."""


def numbered_networks(rows: Sequence[NetworkRow]) -> tuple[list[str], list[NetworkGroup]]:
    """The joint names (network by network, in row order) and one ``NetworkGroup`` per row."""
    names: list[str] = []
    groups: list[NetworkGroup] = []
    for name, n_joints, hidden in rows:
        joints = tuple(f"{name}_{i}" for i in range(n_joints))
        names += joints
        groups.append(NetworkGroup(name, joints, hidden))
    return names, groups
