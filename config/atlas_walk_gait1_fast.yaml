# Atlas walks gait 1 at 6 s per step (4x the thesis's pace): atlas_walk_gait1 (which this extends) with
# extra damping on each stance ankle, weighted by the foot's measured normal force. At this pace the
# body sways on the stance ankle, whose own K_d is capped at the free foot's inertia; damping each
# ankle by K_s x min(1, F_n / full_load_n) damps the loaded foot and leaves the light one (at lift-off)
# alone (nd_control.stance_damping; README, chapter 8.5.2: the pace table and what made 6 s fall).
# Without the damping this pace falls in the 4th step.
nd_run:
  ros__parameters:
    extends: atlas_walk_gait1
    description: "Atlas walks gait 1 at 6 s per step (4x the thesis's pace) with load-weighted stance-ankle damping"
nd_trajectory:
  ros__parameters:
    gait.step_period_s: 6.0
nd_control:
  ros__parameters:
    stance_damping.left_joints: [l_leg_aky, l_leg_akx]
    stance_damping.right_joints: [r_leg_aky, r_leg_akx]
    stance_damping.kd: [30.0]              # N m s/rad on each stance ankle joint at full load
    stance_damping.full_load_n: 900.0      # weight min(1, F_n / 900 N) per foot (Atlas weighs 892 N)
