# Atlas walks (thesis 8.5.2, gait 2): gait 1 (atlas_walk_gait1.yaml, which this extends) plus arm swing:
# each hand's x follows the swing-foot x curve, the hand opposite the swing foot swinging forward with it
# (x_hand = x_com + offset +- gain (x_right_foot - x_left_foot) / 2, from the learned curves), so the task
# vector is x_e in R^14: COM, torso rpy, swing-foot pose and the two hands' x, all in the support foot's frame.
nd_run:
  ros__parameters:
    extends: atlas_walk_gait1
    description: "Atlas walks (thesis 8.5.2, gait 2): gait 1 with the hands' x following the swing-foot x (x_e in R^14)"
nd_trajectory:
  ros__parameters:
    walk.arm_swing: true
    gait.arm_swing_gain: 0.5           # hand swing +-0.5 x half the feet's x distance: +-8.75 cm at 0.35 m steps
    gait.hand_offset_x_m: 0.0263       # the hands' x ahead of the COM in the start posture (bench/atlas_walk_start.py)
nd_ik:
  ros__parameters:
    humanoid.hands: [left, right]      # + the x row of each hand: 14 rows x 28 joints
