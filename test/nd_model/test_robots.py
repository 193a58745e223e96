"""Robot descriptions by ``package://``: an installed package's URDF and its meshes (example-robot-data's
Talos), for the kinematic models and for the simulator."""

import xml.etree.ElementTree as ET

import pytest

from nd_common.errors import ConfigError
from nd_model.perturbation import PlantPerturbation, write_perturbed_urdf
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF, mesh_search_root, package_share_dir, resolve_urdf

TALOS = "package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf"


def test_a_package_uri_resolves_to_the_installed_file():
    path = resolve_urdf(TALOS)
    assert path.is_file() and path.parts[-4:] == ("robots", "talos_data", "robots", "talos_reduced.urdf")
    assert path.is_relative_to(package_share_dir("example-robot-data"))
    robot = RobotModel(path, floating_base=True)
    assert len(robot.joint_names) == 32 and robot.total_mass == pytest.approx(90.272192)


def test_the_simulator_finds_the_package_meshes_below_one_search_root():
    path = resolve_urdf(TALOS)
    root = mesh_search_root(path)
    meshes = [m.get("filename") for m in ET.parse(path).getroot().iter("mesh")]
    assert meshes and all(m.startswith("package://example-robot-data/") for m in meshes)
    assert all((root / m.removeprefix("package://")).is_file() for m in meshes)
    assert mesh_search_root(THREE_LINK_URDF) is None  # no package in it


@pytest.mark.parametrize("value, message", [
    ("package://no-such-package/robot.urdf", "package 'no-such-package' not found"),
    ("package://example-robot-data/robots/no_such.urdf", "URDF file not found"),
])
def test_a_missing_package_or_file_names_the_key(value, message):
    with pytest.raises(ConfigError) as error:
        resolve_urdf(value, "nd_sim_bridge.robot.urdf")
    assert error.value.key == "nd_sim_bridge.robot.urdf" and message in str(error.value)


def test_a_perturbed_copy_keeps_the_package_meshes(tmp_path):
    perturbation = PlantPerturbation(mass_scale=1.1, payload_kg=2.0, payload_link="torso_2_link")
    copy = write_perturbed_urdf(resolve_urdf(TALOS), perturbation, tmp_path / "talos.urdf")
    meshes = [m.get("filename") for m in ET.parse(copy).getroot().iter("mesh")]
    assert meshes and all(m.startswith("/") and tmp_path.joinpath(m).is_file() for m in meshes)
    assert RobotModel(copy, floating_base=True).total_mass == pytest.approx(1.1 * 90.272192 + 2.0)
