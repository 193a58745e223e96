"""A perturbed copy of a URDF: the "true" plant of the model-uncertainty scenario, for PyBullet.

The simulator loads the copy while the controllers keep the nominal model. Perturbations:
link masses (and inertias, same shape) scaled, a payload (a solid sphere on a fixed joint)
added to a link, and ``<dynamics damping friction>`` set on every moving joint (viscous N m s/rad,
Coulomb N m; simulators and the numpy arm apply them, Pinocchio's RNEA ignores them).
Relative mesh paths are made absolute so the copy can live anywhere.

This is the one perturbation that goes through a file: PyBullet's ``loadURDF`` reads only a path,
and ``changeDynamics`` can scale a link's mass but cannot move its centre of mass (a payload does),
so the bridge writes the copy, loads it and deletes it at once. The controllers' wrong models are
built in memory on the Pinocchio model (``RobotModel.scaled``, ``RobotModel.with_payload``).
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from nd_common.errors import NdError

INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


class UrdfPerturbError(NdError):
    """The URDF cannot be read or the perturbation does not fit it."""


@dataclass(frozen=True)
class PlantPerturbation:
    """What differs between the simulated arm and the controller's model."""

    mass_scale: float = 1.3
    payload_kg: float = 1.0
    payload_link: str = "ee_link"
    payload_xyz_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    payload_radius_m: float = 0.05
    damping_n_m_s: float = 0.5
    friction_n_m: float = 1.0
    links: tuple[str, ...] | None = None  # links whose mass is scaled; None: every link with an inertial

    @property
    def payload_inertia_kg_m2(self) -> float:
        """Solid sphere about its centre: 2/5 m r^2."""
        return 0.4 * self.payload_kg * self.payload_radius_m**2


def _fmt(value: float) -> str:
    return repr(float(value))


def perturb_urdf_tree(root: ET.Element, perturbation: PlantPerturbation) -> None:
    """Apply ``perturbation`` to a parsed URDF in place."""
    p = perturbation
    links = {link.get("name", ""): link for link in root.findall("link")}
    scaled = set(links) if p.links is None else set(p.links)
    unknown = scaled - set(links)
    if unknown:
        raise UrdfPerturbError("links to scale are not in the URDF", unknown=sorted(unknown))
    for name in scaled:
        inertial = links[name].find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        if mass is None:
            raise UrdfPerturbError("an inertial without a mass", link=name)
        mass.set("value", _fmt(float(mass.attrib["value"]) * p.mass_scale))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for key in INERTIA_KEYS:
                if (value := inertia.get(key)) is not None:
                    inertia.set(key, _fmt(float(value) * p.mass_scale))
    for joint in root.findall("joint"):
        if joint.get("type") in ("revolute", "continuous", "prismatic"):
            dynamics = joint.find("dynamics")
            if dynamics is None:
                dynamics = ET.SubElement(joint, "dynamics")
            dynamics.set("damping", _fmt(p.damping_n_m_s))
            dynamics.set("friction", _fmt(p.friction_n_m))
    if p.payload_kg > 0:
        if p.payload_link not in links:
            raise UrdfPerturbError("payload link is not in the URDF", link=p.payload_link, known=sorted(links))
        if "payload" in links:
            raise UrdfPerturbError("the URDF already has a link named 'payload'")
        xyz = " ".join(_fmt(v) for v in p.payload_xyz_m)
        i = _fmt(p.payload_inertia_kg_m2)
        payload = ET.SubElement(root, "link", name="payload")
        inertial = ET.SubElement(payload, "inertial")
        ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=_fmt(p.payload_kg))
        ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
        visual = ET.SubElement(payload, "visual")
        ET.SubElement(ET.SubElement(visual, "geometry"), "sphere", radius=_fmt(p.payload_radius_m))
        joint = ET.SubElement(root, "joint", name="payload_joint", type="fixed")
        ET.SubElement(joint, "parent", link=p.payload_link)
        ET.SubElement(joint, "child", link="payload")
        ET.SubElement(joint, "origin", xyz=xyz, rpy="0 0 0")


def _absolute_meshes(root: ET.Element, source_dir: Path) -> None:
    """Relative and ``package://`` mesh paths made absolute: the copy lives in another folder."""
    from nd_model.robots import PACKAGE_SCHEME, resolve_package_uri

    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        if filename.startswith(PACKAGE_SCHEME):
            mesh.set("filename", str(resolve_package_uri(filename, "robot.urdf")))
        elif filename and "://" not in filename and not os.path.isabs(filename):
            mesh.set("filename", str((source_dir / filename).resolve()))


def write_perturbed_urdf(source: str | Path, perturbation: PlantPerturbation = PlantPerturbation(),
                         out_path: str | Path | None = None) -> Path:
    """Write a perturbed copy of ``source``; to a new temporary file unless ``out_path`` is given."""
    source = Path(source)
    try:
        tree = ET.parse(source)
    except (OSError, ET.ParseError) as error:
        raise UrdfPerturbError(f"cannot read the URDF: {error}", path=str(source)) from error
    root = tree.getroot()
    perturb_urdf_tree(root, perturbation)
    _absolute_meshes(root, source.parent)
    if out_path is None:
        handle, name = tempfile.mkstemp(prefix=f"{source.stem}_perturbed_", suffix=".urdf")
        os.close(handle)
        out_path = name
    out = Path(out_path)
    ET.indent(tree)
    tree.write(out, encoding="unicode", xml_declaration=True)
    return out
