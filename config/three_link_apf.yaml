# Thesis ch. 5: three_link_linear (which this extends: the same circle, via points, start and controller)
# with the superquadric APF planner between via points; repulsive potentials sit at the singular
# configurations found by the singularity map ((q2, q3) in {0, pi}^2, q1 free), and the via-point IK
# descends the same potential in its null space (src/nd_ik/README.md: design and ablation).
nd_run:
  ros__parameters:
    extends: three_link_linear
    description: "ch. 5: via-point IK + superquadric APF joint planner + computed torque"
nd_ik:
  ros__parameters:
    via.method: apf
    via.ik: aware
