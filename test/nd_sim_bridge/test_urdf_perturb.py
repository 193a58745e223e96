"""The perturbed-URDF helper: Pinocchio loads the copy and it matches the numpy arm's perturbation."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import nd_sim_bridge
from nd_control.arm_model import three_link_arm
from nd_ik.robot_model import RobotModel
from nd_sim_bridge.urdf_perturb import PlantPerturbation, UrdfPerturbError, write_perturbed_urdf

URDF = Path(nd_sim_bridge.__file__).parent / "robots" / "three_link" / "three_link.urdf"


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
