"""Joint-trajectory node: Pinocchio kinematics, M-ZNN singularity-robust CLIK, superquadric APF planner, baselines."""
