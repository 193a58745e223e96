"""Write ``atlas.urdf`` from the project's Atlas tables (``links.csv``, ``joints.csv``, ``shapes.csv``).

    python -m nd_model.robots.atlas.generate            # rewrite atlas.urdf next to the tables
    python -m nd_model.robots.atlas.generate --check    # exit 1 if atlas.urdf is out of date
    python -m nd_model.robots.atlas.generate -o out.urdf

The tables are the source of truth; the URDF is generated, committed, and must match the
tables byte for byte (a test regenerates it). Numbers are written in Python's shortest
round-trip form, so the URDF carries exactly the tables' values.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from nd_common.errors import NdError

HERE = Path(__file__).resolve().parent
URDF_NAME = "atlas.urdf"
ROBOT_NAME = "atlas"
ROOT_LINK = "pelvis"
MATERIAL = ("atlas_grey", "0.6 0.6 0.65 1")

LINK_COLUMNS = ("link", "mass_kg", "com_x_m", "com_y_m", "com_z_m",
                "ixx_kgm2", "ixy_kgm2", "ixz_kgm2", "iyy_kgm2", "iyz_kgm2", "izz_kgm2")
JOINT_COLUMNS = ("joint", "type", "parent", "child", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad",
                 "axis_x", "axis_y", "axis_z", "lower_rad", "upper_rad", "effort_nm", "velocity_rad_s",
                 "damping_nms_rad", "friction_nm")
SHAPE_COLUMNS = ("link", "use", "shape", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad",
                 "size_x_m", "size_y_m", "size_z_m", "radius_m", "length_m")
JOINT_TYPES = ("revolute", "fixed")
SHAPE_USES = ("both", "collision", "visual")
SHAPE_KINDS = ("box", "cylinder", "sphere")


class AtlasTableError(NdError):
    """A row of the Atlas tables is malformed or inconsistent."""


@dataclass(frozen=True)
class LinkRow:
    name: str
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kgm2: tuple[float, float, float, float, float, float]  # ixx ixy ixz iyy iyz izz about the COM


@dataclass(frozen=True)
class Origin:
    """A URDF ``<origin>``: the translation (m) and roll-pitch-yaw (rad) in the parent's frame."""

    xyz_m: tuple[float, float, float]
    rpy_rad: tuple[float, float, float]

    def xml(self) -> str:
        return f'<origin xyz="{_vec(self.xyz_m)}" rpy="{_vec(self.rpy_rad)}"/>'


@dataclass(frozen=True)
class Revolute:
    """What only a revolute joint has: its axis, ``<limit>`` and ``<dynamics>``."""

    axis: tuple[float, float, float]
    lower_rad: float
    upper_rad: float
    effort_nm: float
    velocity_rad_s: float
    damping_nms_rad: float
    friction_nm: float


@dataclass(frozen=True)
class JointRow:
    name: str
    type: str
    parent: str
    child: str
    origin: Origin
    revolute: Revolute | None = None  # None for a fixed joint


@dataclass(frozen=True)
class ShapeRow:
    link: str
    use: str
    shape: str
    origin: Origin
    size_m: tuple[float, float, float] | None = None
    radius_m: float | None = None
    length_m: float | None = None


@dataclass(frozen=True)
class AtlasTables:
    links: tuple[LinkRow, ...]
    joints: tuple[JointRow, ...]
    shapes: tuple[ShapeRow, ...]


def _read_csv(path: Path, columns: Sequence[str]) -> list[tuple[int, dict[str, str]]]:
    if not path.is_file():
        raise AtlasTableError("table not found", path=str(path))
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        if tuple(reader.fieldnames or ()) != tuple(columns):
            raise AtlasTableError("unexpected columns", path=str(path), expected=list(columns), got=reader.fieldnames)
        return [(line, row) for line, row in enumerate(reader, start=2)]


def _number(path: Path, line: int, row: dict[str, str], column: str) -> float:
    text = (row.get(column) or "").strip()
    try:
        value = float(text)
    except ValueError:
        raise AtlasTableError("not a number", path=path.name, line=line, column=column, value=text) from None
    if not math.isfinite(value):
        raise AtlasTableError("not finite", path=path.name, line=line, column=column, value=text)
    return value


def _triple(path: Path, line: int, row: dict[str, str], columns: Sequence[str]) -> tuple[float, float, float]:
    x, y, z = (_number(path, line, row, c) for c in columns)
    return (x, y, z)


def _origin(path: Path, line: int, row: dict[str, str], columns: Sequence[str]) -> Origin:
    """The origin in six columns: x, y, z (m), roll, pitch, yaw (rad)."""
    return Origin(_triple(path, line, row, columns[:3]), _triple(path, line, row, columns[3:6]))


def _blank(path: Path, line: int, row: dict[str, str], columns: Sequence[str]) -> None:
    filled = [c for c in columns if (row.get(c) or "").strip()]
    if filled:
        raise AtlasTableError("columns must be empty for this row", path=path.name, line=line, columns=filled)


def load_tables(directory: Path = HERE) -> AtlasTables:
    """Read and validate the three tables (tree structure, units' signs, inertia plausibility)."""
    links_path, joints_path, shapes_path = directory / "links.csv", directory / "joints.csv", directory / "shapes.csv"
    links = []
    for line, row in _read_csv(links_path, LINK_COLUMNS):
        mass = _number(links_path, line, row, "mass_kg")
        inertia = tuple(_number(links_path, line, row, c) for c in LINK_COLUMNS[5:])
        if mass < 0 or inertia[0] < 0 or inertia[3] < 0 or inertia[5] < 0:
            raise AtlasTableError("negative mass or principal inertia", path=links_path.name, line=line, link=row["link"])
        links.append(LinkRow(row["link"], mass, _triple(links_path, line, row, LINK_COLUMNS[2:5]), inertia))  # type: ignore[arg-type]
    joints = []
    for line, row in _read_csv(joints_path, JOINT_COLUMNS):
        kind = row["type"]
        if kind not in JOINT_TYPES:
            raise AtlasTableError("unknown joint type", path=joints_path.name, line=line, type=kind, known=JOINT_TYPES)
        origin = _origin(joints_path, line, row, JOINT_COLUMNS[4:10])
        revolute = None
        if kind == "fixed":
            _blank(joints_path, line, row, JOINT_COLUMNS[10:])
        else:
            axis = _triple(joints_path, line, row, JOINT_COLUMNS[10:13])
            limits = [_number(joints_path, line, row, c) for c in JOINT_COLUMNS[13:]]
            lower, upper, effort, velocity, damping, friction = limits
            if not lower <= upper or min(effort, velocity, damping, friction) < 0 or math.hypot(*axis) < 0.99:
                raise AtlasTableError("bad limits or axis", path=joints_path.name, line=line, joint=row["joint"])
            revolute = Revolute(axis, lower, upper, effort, velocity, damping, friction)
        joints.append(JointRow(row["joint"], kind, row["parent"], row["child"], origin, revolute))
    shapes = []
    for line, row in _read_csv(shapes_path, SHAPE_COLUMNS):
        if row["use"] not in SHAPE_USES or row["shape"] not in SHAPE_KINDS:
            raise AtlasTableError("unknown use or shape", path=shapes_path.name, line=line, use=row["use"], shape=row["shape"])
        shape = partial(ShapeRow, row["link"], row["use"], row["shape"], _origin(shapes_path, line, row, SHAPE_COLUMNS[3:9]))
        if row["shape"] == "box":
            _blank(shapes_path, line, row, ("radius_m", "length_m"))
            shapes.append(shape(size_m=_triple(shapes_path, line, row, SHAPE_COLUMNS[9:12])))
        elif row["shape"] == "cylinder":
            _blank(shapes_path, line, row, SHAPE_COLUMNS[9:12])
            shapes.append(shape(radius_m=_number(shapes_path, line, row, "radius_m"),
                                length_m=_number(shapes_path, line, row, "length_m")))
        else:
            _blank(shapes_path, line, row, (*SHAPE_COLUMNS[9:12], "length_m"))
            shapes.append(shape(radius_m=_number(shapes_path, line, row, "radius_m")))
    tables = AtlasTables(tuple(links), tuple(joints), tuple(shapes))
    _check_tree(tables)
    return tables


def _check_tree(tables: AtlasTables) -> None:
    names = [link.name for link in tables.links]
    if len(set(names)) != len(names) or names[0] != ROOT_LINK:
        raise AtlasTableError("link names must be unique and start with the root", root=ROOT_LINK, first=names[0])
    joint_names = [j.name for j in tables.joints]
    if len(set(joint_names)) != len(joint_names):
        raise AtlasTableError("joint names must be unique")
    children = [j.child for j in tables.joints]
    unknown = sorted({j.parent for j in tables.joints} - set(names) | set(children) - set(names)
                     | {s.link for s in tables.shapes} - set(names))
    if unknown:
        raise AtlasTableError("links used but not in links.csv", links=unknown)
    if sorted(children) != sorted(names[1:]):
        raise AtlasTableError("every link but the root must be the child of exactly one joint",
                              orphans=sorted(set(names[1:]) - set(children)))


def _fmt(value: float) -> str:
    """Shortest round-trip decimal; no negative zero."""
    return "0" if value == 0.0 else repr(float(value))


def _vec(values: Sequence[float]) -> str:
    return " ".join(_fmt(v) for v in values)


def _geometry(shape: ShapeRow) -> str:
    if shape.shape == "box":
        return f'<box size="{_vec(shape.size_m)}"/>'  # type: ignore[arg-type]
    if shape.shape == "cylinder":
        return f'<cylinder radius="{_fmt(shape.radius_m)}" length="{_fmt(shape.length_m)}"/>'  # type: ignore[arg-type]
    return f'<sphere radius="{_fmt(shape.radius_m)}"/>'  # type: ignore[arg-type]


def _link_xml(link: LinkRow, shapes: Sequence[ShapeRow]) -> list[str]:
    ixx, ixy, ixz, iyy, iyz, izz = (_fmt(v) for v in link.inertia_kgm2)
    lines = [f'  <link name="{link.name}">',
             "    <inertial>",
             f'      <origin xyz="{_vec(link.com_m)}" rpy="0 0 0"/>',
             f'      <mass value="{_fmt(link.mass_kg)}"/>',
             f'      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>',
             "    </inertial>"]
    for tag in ("visual", "collision"):
        for shape in shapes:
            if shape.use not in ("both", tag):
                continue
            lines += [f"    <{tag}>",
                      f"      {shape.origin.xml()}",
                      f"      <geometry>{_geometry(shape)}</geometry>"]
            if tag == "visual":
                lines.append(f'      <material name="{MATERIAL[0]}"/>')
            lines.append(f"    </{tag}>")
    lines.append("  </link>")
    return lines


def _joint_xml(joint: JointRow) -> list[str]:
    lines = [f'  <joint name="{joint.name}" type="{joint.type}">',
             f'    <parent link="{joint.parent}"/>',
             f'    <child link="{joint.child}"/>',
             f"    {joint.origin.xml()}"]
    revolute = joint.revolute
    if revolute is not None:
        lines += [f'    <axis xyz="{_vec(revolute.axis)}"/>',
                  f'    <limit lower="{_fmt(revolute.lower_rad)}" upper="{_fmt(revolute.upper_rad)}" '
                  f'effort="{_fmt(revolute.effort_nm)}" velocity="{_fmt(revolute.velocity_rad_s)}"/>',
                  f'    <dynamics damping="{_fmt(revolute.damping_nms_rad)}" friction="{_fmt(revolute.friction_nm)}"/>']
    lines.append("  </joint>")
    return lines


def urdf_text(tables: AtlasTables) -> str:
    """The URDF document for ``tables`` (deterministic: same tables, same bytes)."""
    lines = ['<?xml version="1.0"?>',
             "<!-- GENERATED by `python -m nd_model.robots.atlas.generate` from links.csv, joints.csv and",
             "     shapes.csv: edit the tables, not this file. Figures: OSRF drcsim atlas_description",
             "     (Apache 2.0); see README.md for provenance and differences from upstream. -->",
             f'<robot name="{ROBOT_NAME}">',
             f'  <material name="{MATERIAL[0]}"><color rgba="{MATERIAL[1]}"/></material>']
    for link in tables.links:
        lines += _link_xml(link, [s for s in tables.shapes if s.link == link.name])
    for joint in tables.joints:
        lines += _joint_xml(joint)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tables", type=Path, default=HERE, help="directory of links.csv, joints.csv, shapes.csv")
    parser.add_argument("-o", "--output", type=Path, default=None, help=f"URDF to write (default: {URDF_NAME} beside the tables)")
    parser.add_argument("--check", action="store_true", help="do not write; exit 1 if the URDF differs from the tables")
    args = parser.parse_args(argv)
    output = args.output or args.tables / URDF_NAME
    text = urdf_text(load_tables(args.tables))
    if args.check:
        current = output.read_text() if output.is_file() else ""
        if current != text:
            print(f"{output} is out of date: run python -m nd_model.robots.atlas.generate", file=sys.stderr)
            return 1
        print(f"{output} is up to date")
        return 0
    output.write_text(text)
    print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
