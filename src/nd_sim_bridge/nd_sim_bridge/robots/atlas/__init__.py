"""The project's DRC-era Atlas (28 DOF): tables, generator and the generated URDF (see README.md)."""

from pathlib import Path

#: The generated URDF (root link ``pelvis``; sole frames ``l_foot_sole`` / ``r_foot_sole``).
ATLAS_URDF = Path(__file__).resolve().parent / "atlas.urdf"
