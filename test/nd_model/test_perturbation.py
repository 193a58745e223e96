"""Model perturbation: the plant's URDF copy (Pinocchio loads it and it matches the numpy arm's perturbation)
and the in-memory perturbed Pinocchio models, which must equal that copy."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from nd_control.arm_model import three_link_arm
from nd_model.perturbation import PlantPerturbation, UrdfPerturbError, write_perturbed_urdf
from nd_model.robot_model import ModelError, RobotModel
from nd_model.robots import THREE_LINK_URDF
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD

URDF = THREE_LINK_URDF


def test_perturbed_copy_matches_the_numpy_arm(tmp_path):
    perturbation = PlantPerturbation(mass_scale=1.3, payload_kg=1.0, payload_link="ee_link",
                                     damping_n_m_s=0.5, friction_n_m=1.0)
    path = write_perturbed_urdf(URDF, perturbation, tmp_path / "true.urdf")
    nominal, true = RobotModel(URDF), RobotModel(path)
    assert true.joint_names == nominal.joint_names
    assert true.total_mass == pytest.approx(1.3 * nominal.total_mass + 1.0)
    arm = three_link_arm().with_mass_scale(1.3).with_payload(1.0, link=2, distance_m=0.6,
                                                             inertia_kg_m2=perturbation.payload_inertia_kg_m2)
    rng = np.random.default_rng(3)
    for q, qdot in zip(rng.uniform(-3, 3, (10, 3)), rng.uniform(-3, 3, (10, 3)), strict=True):
        assert np.allclose(true.mass_matrix(q), arm.mass_matrix(q), atol=1e-12)
        assert np.allclose(true.bias_forces(q, qdot), arm.bias_forces(q, qdot), atol=1e-10)
        assert not np.allclose(nominal.mass_matrix(q), arm.mass_matrix(q), atol=1e-3)
    joints = {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}
    for name in ("joint1", "joint2", "joint3"):
        dynamics = joints[name].find("dynamics")
        assert float(dynamics.get("damping")) == 0.5 and float(dynamics.get("friction")) == 1.0
    assert joints["payload_joint"].find("parent").get("link") == "ee_link"


def test_default_writes_a_new_temporary_file_and_leaves_the_source_alone():
    before = URDF.read_text()
    path = write_perturbed_urdf(URDF)
    try:
        assert path.is_file() and path != URDF and URDF.read_text() == before
    finally:
        path.unlink()


def test_relative_mesh_paths_become_absolute(tmp_path):
    source = tmp_path / "src" / "robot.urdf"
    source.parent.mkdir()
    source.write_text('<robot name="r"><link name="a"><inertial><mass value="2"/>'
                      '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
                      '<visual><geometry><mesh filename="meshes/a.stl"/></geometry></visual></link></robot>')
    out = write_perturbed_urdf(source, PlantPerturbation(payload_kg=0.0, mass_scale=2.0), tmp_path / "o.urdf")
    root = ET.parse(out).getroot()
    assert root.find(".//mesh").get("filename") == str(source.parent / "meshes" / "a.stl")
    assert float(root.find(".//mass").get("value")) == 4.0
    assert float(root.find(".//inertia").get("izz")) == 2.0


def test_bad_links_are_named():
    with pytest.raises(UrdfPerturbError, match="payload link"):
        write_perturbed_urdf(URDF, PlantPerturbation(payload_link="hand"))
    with pytest.raises(UrdfPerturbError, match="links to scale"):
        write_perturbed_urdf(URDF, PlantPerturbation(links=("link9",)))


def _same_dynamics(a: RobotModel, b: RobotModel, q: np.ndarray, qdot: np.ndarray) -> None:
    assert a.total_mass == pytest.approx(b.total_mass, rel=1e-14)
    assert np.allclose(a.mass_matrix(q), b.mass_matrix(q), rtol=1e-12, atol=1e-12)
    assert np.allclose(a.bias_forces(q, qdot), b.bias_forces(q, qdot), rtol=1e-12, atol=1e-11)


def test_in_memory_scale_and_payload_equal_the_urdf_copy(tmp_path):
    perturbation = PlantPerturbation(mass_scale=1.3, payload_kg=1.0, payload_link="ee_link",
                                     payload_xyz_m=(0.05, -0.02, 0.01), payload_radius_m=0.07)
    from_file = RobotModel(write_perturbed_urdf(URDF, perturbation, tmp_path / "true.urdf"))
    nominal = RobotModel(URDF)
    in_memory = nominal.scaled(mass=1.3).with_payload("ee_link", 1.0, (0.05, -0.02, 0.01), radius_m=0.07)
    rng = np.random.default_rng(5)
    for q, qdot in zip(rng.uniform(-3, 3, (5, 3)), rng.uniform(-3, 3, (5, 3)), strict=True):
        _same_dynamics(in_memory, from_file, q, qdot)
    assert nominal.total_mass == pytest.approx(from_file.total_mass - 1.0 - 0.3 * nominal.total_mass)  # untouched
    assert in_memory.joint_names == nominal.joint_names and in_memory.urdf_path == nominal.urdf_path


def test_in_memory_scale_of_atlas_equals_the_urdf_copy(tmp_path):
    """Floating base, links merged over fixed joints and rotated inertial frames: still the same model."""
    copy = write_perturbed_urdf(ATLAS_URDF, PlantPerturbation(mass_scale=0.8, payload_kg=0.0), tmp_path / "a.urdf")
    from_file = RobotModel(copy, floating_base=True)
    in_memory = RobotModel(ATLAS_URDF, floating_base=True).scaled(mass=0.8)
    q = np.array([STANCE_RAD.get(name, 0.0) for name in in_memory.joint_names])
    _same_dynamics(in_memory, from_file, q, np.linspace(-1.0, 1.0, len(q)))
    com = in_memory.configuration(q).com(), from_file.configuration(q).com()
    assert np.allclose(*com, atol=1e-14)


def test_in_memory_perturbation_refuses_bad_values():
    nominal = RobotModel(URDF)
    with pytest.raises(ModelError, match="mass scale"):
        nominal.scaled(mass=0.0)
    with pytest.raises(ModelError, match="unknown frame"):
        nominal.with_payload("hand", 1.0)
    with pytest.raises(ModelError, match="payload mass"):
        nominal.with_payload("ee_link", -1.0)
