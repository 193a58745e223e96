"""The project's DRC-era Atlas (28 DOF): tables, generator and the generated URDF (see README.md)."""

from pathlib import Path

#: The generated URDF (root link ``pelvis``; sole frames ``l_foot_sole`` / ``r_foot_sole``).
ATLAS_URDF = Path(__file__).resolve().parent / "atlas.urdf"

#: A bent-knee standing posture with the arms down beside the body (rad; unnamed joints 0), used by
#: tests and examples; arm joints whose lower limit is 0 (ely, wry) are inside their range.
STANCE_RAD = {"l_leg_hpy": -0.4, "r_leg_hpy": -0.4, "l_leg_kny": 0.9, "r_leg_kny": 0.9, "l_leg_aky": -0.5,
              "r_leg_aky": -0.5, "l_arm_shx": -1.3, "r_arm_shx": 1.3, "l_arm_ely": 0.3, "r_arm_ely": 0.3,
              "l_arm_elx": 0.5, "r_arm_elx": -0.5, "l_arm_wry": 0.2, "r_arm_wry": 0.2}
