"""The measured centre of pressure: the weighted mean of the contact points, and in the world a box
with an off-centre load and a two-footed body standing on the ground (statics: COP below the COM)."""

from pathlib import Path

import numpy as np
import pytest

from nd_sim_bridge.cop import center_of_pressure
from nd_sim_bridge.world import SimWorld, WorldSpec

BOX = '<box size="{}"/>'
INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'


def test_cop_is_the_normal_force_weighted_mean():
    points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 0.0]]
    assert center_of_pressure(points, [1.0, 1.0, 2.0], 0.0) == pytest.approx([0.75, 1.0, 0.0])
    assert center_of_pressure(points, [0.0, 3.0, 0.0], 0.0) == pytest.approx([1.0, 0.0, 0.0])


def test_no_cop_without_load():
    """At or below the threshold (or with no points) there is no COP: None, never a made-up point."""
    assert center_of_pressure([[0.0, 0.0, 0.0]], [5.0], 5.0) is None
    assert center_of_pressure(np.zeros((0, 3)), np.zeros(0), 5.0) is None
    with pytest.raises(ValueError, match="2 contact points but 1 normal forces"):
        center_of_pressure(np.zeros((2, 3)), [1.0], 0.0)


def write(tmp_path: Path, name: str, links: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="{name}">{links}</robot>')
    return path


def link(name: str, mass: float, box: str | None = None) -> str:
    collision = f"<collision><geometry>{BOX.format(box)}</geometry></collision>" if box else ""
    return f'<link name="{name}"><inertial><mass value="{mass}"/>{INERTIA}</inertial>{collision}</link>'


def fixed(parent: str, child: str, xyz: str) -> str:
    return (f'<joint name="{parent}_{child}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/></joint>')


def settled(path: Path, contact_links: tuple[str, ...], height_m: float) -> tuple[SimWorld, np.ndarray | None]:
    world = SimWorld(WorldSpec(str(path), fixed_base=False, ground_plane=True, base_position_m=(0.3, -0.2, height_m),
                               contact_links=contact_links))
    for _ in range(1500):
        world.step()
    return world, world.center_of_pressure()


@pytest.mark.parametrize("offset_m", [0.0, 0.1, -0.15])
def test_cop_of_a_box_moves_towards_its_load(tmp_path, offset_m):
    """A 2 kg box (0.4 x 0.2 m footprint) with a 2 kg load offset_m along x on top: at rest the COP is
    under the COM, offset_m / 2 from the box's centre."""
    path = write(tmp_path, "box", link("box", 2.0, "0.4 0.2 0.1") + fixed("box", "load", f"{offset_m} 0 0.05")
                 + link("load", 2.0))
    world, cop = settled(path, ("box",), 0.06)
    centre = world.base_pose()[0]
    assert cop is not None
    assert cop[0] - centre[0] == pytest.approx(offset_m / 2, abs=2e-3)
    assert cop[1] == pytest.approx(centre[1], abs=2e-3) and cop[2] == pytest.approx(0.0, abs=1e-3)
    world.close()


def test_cop_of_two_feet(tmp_path):
    """A body on two feet 0.3 m apart in y, 3 kg over the left one: the COP lies between the feet at
    the COM's ground projection; with one foot listed it is that foot's own COP (inside its sole), and above the ground
    (nothing touches) there is none."""
    body = (link("pelvis", 1.0) + fixed("pelvis", "l_foot", "0 0.15 -0.2") + link("l_foot", 1.0, "0.2 0.1 0.05")
            + fixed("pelvis", "r_foot", "0 -0.15 -0.2") + link("r_foot", 1.0, "0.2 0.1 0.05")
            + fixed("pelvis", "load", "0 0.15 0") + link("load", 3.0))
    path = write(tmp_path, "biped", body)
    world, cop = settled(path, ("l_foot", "r_foot"), 0.226)
    com = world.center_of_mass()
    assert cop is not None
    assert cop[:2] == pytest.approx(com[:2], abs=2e-3)
    assert com[1] - world.base_pose()[0][1] == pytest.approx(0.15 * 3 / 6, abs=1e-4)  # towards the left foot
    points, forces = world.foot_contact_points()
    assert len(points) >= 2 and forces.sum() == pytest.approx(6 * 9.81, rel=1e-2)
    world.close()
    left_only, cop_left = settled(path, ("l_foot",), 0.226)
    foot = left_only.link_pose("l_foot")[0]
    assert cop_left is not None and abs(cop_left[0] - foot[0]) <= 0.1 and abs(cop_left[1] - foot[1]) <= 0.05
    left_only.close()
    flying, none = settled(path, ("l_foot", "r_foot"), 50.0)
    assert none is None
    flying.close()
