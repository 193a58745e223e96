"""The project's Atlas description: generated URDF up to date, and numerically equal to the
reference description (when the reference folder is present; set ND_ATLAS_REFERENCE to point
elsewhere)."""

from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from nd_model.robots.atlas import ATLAS_URDF
from nd_model.robots.atlas.generate import HERE, AtlasTableError, load_tables, main, urdf_text

REPO = Path(__file__).resolve().parents[2]
REFERENCE_DIR = Path(os.environ.get("ND_ATLAS_REFERENCE", REPO.parent / "shared" / "reference" / "atlas"))
REFERENCE_URDF = REFERENCE_DIR / "atlas_v3_v1inertia_prim.urdf"
TOTAL_MASS_KG = 90.9776
needs_reference = pytest.mark.skipif(not REFERENCE_URDF.is_file(), reason=f"no reference Atlas at {REFERENCE_DIR}")


def _floats(text: str | None, default: str = "0 0 0") -> np.ndarray:
    return np.array([float(v) for v in (text or default).split()])


def _urdf_joints(path: Path) -> dict[str, ET.Element]:
    return {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}


def _urdf_links(path: Path) -> dict[str, ET.Element]:
    return {link.get("name"): link for link in ET.parse(path).getroot().findall("link")}


def test_generated_urdf_matches_the_tables_byte_for_byte():
    assert urdf_text(load_tables()) == ATLAS_URDF.read_text()
    assert main(["--check"]) == 0


def test_generator_check_detects_a_stale_urdf(tmp_path):
    for name in ("links.csv", "joints.csv", "shapes.csv"):
        shutil.copy(HERE / name, tmp_path / name)
    assert main(["--tables", str(tmp_path)]) == 0
    assert main(["--tables", str(tmp_path), "--check"]) == 0
    links = (tmp_path / "links.csv").read_text().replace("l_foot,1.634,", "l_foot,1.7,")
    (tmp_path / "links.csv").write_text(links)
    assert main(["--tables", str(tmp_path), "--check"]) == 1


@pytest.mark.parametrize(("table", "old", "new", "words"), [
    ("links.csv", "pelvis,14.2529,", "pelvis,heavy,", "not a number"),
    ("joints.csv", "l_leg_kny,revolute,", "l_leg_kny,prismatic,", "unknown joint type"),
    ("joints.csv", ",l_uleg,l_lleg,", ",l_uleg,l_shin,", "not in links.csv"),
    ("shapes.csv", "l_foot,both,box,", "l_foot,both,cone,", "unknown use or shape"),
])
def test_bad_tables_raise_errors_that_name_the_row(tmp_path, table, old, new, words):
    for name in ("links.csv", "joints.csv", "shapes.csv"):
        shutil.copy(HERE / name, tmp_path / name)
    text = (tmp_path / table).read_text()
    assert old in text
    (tmp_path / table).write_text(text.replace(old, new, 1))
    with pytest.raises(AtlasTableError, match=words):
        load_tables(tmp_path)


def test_sole_frames_sit_at_the_centre_of_the_foot_soles():
    tables = load_tables()
    for side in "lr":
        box = next(s for s in tables.shapes if s.link == f"{side}_foot" and s.use in ("both", "collision"))
        sole = next(j for j in tables.joints if j.child == f"{side}_foot_sole")
        assert sole.parent == f"{side}_foot" and sole.type == "fixed"
        expected = np.array(box.origin.xyz_m) - np.array([0.0, 0.0, box.size_m[2] / 2])
        assert np.allclose(sole.origin.xyz_m, expected, atol=1e-12)


@needs_reference
def test_joint_names_axes_and_limits_equal_the_reference():
    ours, ref = _urdf_joints(ATLAS_URDF), _urdf_joints(REFERENCE_URDF)
    ours_revolute = {n for n, j in ours.items() if j.get("type") == "revolute"}
    ref_revolute = {n for n, j in ref.items() if j.get("type") == "revolute"}
    assert ours_revolute == ref_revolute and len(ours_revolute) == 28
    for name in sorted(ref):
        a, b = ours[name], ref[name]
        assert a.get("type") == b.get("type"), name
        assert a.find("parent").get("link") == b.find("parent").get("link"), name
        assert a.find("child").get("link") == b.find("child").get("link"), name
        assert np.array_equal(_floats(a.find("origin").get("xyz")), _floats(b.find("origin").get("xyz"))), name
        assert np.array_equal(_floats(a.find("origin").get("rpy")), _floats(b.find("origin").get("rpy"))), name
        if name not in ref_revolute:
            continue
        assert np.array_equal(_floats(a.find("axis").get("xyz")), _floats(b.find("axis").get("xyz"))), name
        for key in ("lower", "upper", "effort", "velocity"):
            assert float(a.find("limit").get(key)) == float(b.find("limit").get(key)), (name, key)
        for key in ("damping", "friction"):
            assert float(a.find("dynamics").get(key)) == float(b.find("dynamics").get(key)), (name, key)


@needs_reference
def test_link_masses_inertias_and_total_mass_equal_the_reference():
    ours, ref = _urdf_links(ATLAS_URDF), _urdf_links(REFERENCE_URDF)
    assert set(ref) <= set(ours)
    assert set(ours) - set(ref) == {"l_foot_sole", "r_foot_sole"}
    for name, b in ref.items():
        a_in, b_in = ours[name].find("inertial"), b.find("inertial")
        assert float(a_in.find("mass").get("value")) == float(b_in.find("mass").get("value")), name
        assert np.array_equal(_floats(a_in.find("origin").get("xyz")), _floats(b_in.find("origin").get("xyz"))), name
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        assert [float(a_in.find("inertia").get(k)) for k in keys] == [float(b_in.find("inertia").get(k)) for k in keys], name
    for name in ("l_foot_sole", "r_foot_sole"):
        assert float(ours[name].find("inertial").find("mass").get("value")) == 0.0
    ours_model = pin.buildModelFromUrdf(str(ATLAS_URDF), pin.JointModelFreeFlyer())
    ref_model = pin.buildModelFromUrdf(str(REFERENCE_URDF), pin.JointModelFreeFlyer())
    assert pin.computeTotalMass(ours_model) == pytest.approx(pin.computeTotalMass(ref_model), abs=1e-12)
    assert pin.computeTotalMass(ours_model) == pytest.approx(TOTAL_MASS_KG, abs=1e-4)


@needs_reference
def test_forward_kinematics_of_every_link_equals_the_reference():
    ours = pin.buildModelFromUrdf(str(ATLAS_URDF), pin.JointModelFreeFlyer())
    ref = pin.buildModelFromUrdf(str(REFERENCE_URDF), pin.JointModelFreeFlyer())
    ours_data, ref_data = ours.createData(), ref.createData()
    names = [ref.names[j] for j in range(2, ref.njoints)]
    assert sorted(names) == sorted(ours.names[j] for j in range(2, ours.njoints))
    links = [f.name for f in ref.frames if f.type == pin.FrameType.BODY]
    assert len(links) == 33
    rng = np.random.default_rng(7)
    for _ in range(25):
        base = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
        angles = {n: rng.uniform(ref.lowerPositionLimit[ref.joints[ref.getJointId(n)].idx_q],
                                 ref.upperPositionLimit[ref.joints[ref.getJointId(n)].idx_q]) for n in names}
        configurations = []
        for model in (ours, ref):
            q = pin.neutral(model)
            q[:7] = pin.SE3ToXYZQUAT(base)
            for n, angle in angles.items():
                q[model.joints[model.getJointId(n)].idx_q] = angle
            configurations.append(q)
        pin.framesForwardKinematics(ours, ours_data, configurations[0])
        pin.framesForwardKinematics(ref, ref_data, configurations[1])
        for link in links:
            a, b = ours_data.oMf[ours.getFrameId(link)], ref_data.oMf[ref.getFrameId(link)]
            assert np.max(np.abs(a.homogeneous - b.homogeneous)) < 1e-9, link
        assert np.allclose(pin.centerOfMass(ours, ours_data, configurations[0]),
                           pin.centerOfMass(ref, ref_data, configurations[1]), atol=1e-9)


def _pybullet_summary(path: Path) -> tuple[int, float, dict[str, list]]:
    import pybullet as pb

    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(path), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
        n = pb.getNumJoints(body, physicsClientId=client)
        revolute = sum(pb.getJointInfo(body, i, physicsClientId=client)[2] == pb.JOINT_REVOLUTE for i in range(n))
        mass = sum(pb.getDynamicsInfo(body, i, physicsClientId=client)[0] for i in range(-1, n))
        names = {-1: "pelvis"} | {i: pb.getJointInfo(body, i, physicsClientId=client)[12].decode() for i in range(n)}
        shapes = {names[i]: sorted((s[2], *np.round(s[3], 12), *np.round(s[5], 12), *np.round(s[6], 12))
                                   for s in pb.getCollisionShapeData(body, i, physicsClientId=client))
                  for i in range(-1, n)}
        return revolute, mass, shapes
    finally:
        pb.disconnect(client)


def test_pybullet_loads_28_revolute_joints_and_the_total_mass():
    revolute, mass, shapes = _pybullet_summary(ATLAS_URDF)
    assert revolute == 28
    assert mass == pytest.approx(TOTAL_MASS_KG, abs=1e-4)
    assert len(shapes["l_foot"]) == 1 and shapes["l_foot_sole"] == []


@needs_reference
def test_pybullet_collision_shapes_equal_the_reference():
    _, mass, shapes = _pybullet_summary(ATLAS_URDF)
    _, ref_mass, ref_shapes = _pybullet_summary(REFERENCE_URDF)
    assert mass == pytest.approx(ref_mass, abs=1e-9)
    for link, ref_list in ref_shapes.items():
        assert len(shapes[link]) == len(ref_list), link
        for a, b in zip(shapes[link], ref_list, strict=True):
            assert np.allclose(a, b, atol=1e-9), link
