# atlas_walk_dynamic with the feet kept flat: each loaded foot's ankle torques bounded to keep its centre
# of pressure 1 cm inside the sole (nd_control.cop_limit; a stiffer ankle torque only rolls the foot onto
# its edge), and the swing foot moved over the whole single support in a smooth 5 cm arc. The sole is the
# URDF's collision box around the ankle: x from -0.082 to 0.178 m, y +-0.0624 m. Unpushed it walks with
# smaller errors than atlas_walk_dynamic (torso, swing foot, slip, ZMP at the edge, no clamped torque);
# README, "Dynamic walking": the COP limit, and the pushes it survives.
nd_run:
  ros__parameters:
    extends: atlas_walk_dynamic
    description: "atlas_walk_dynamic with the feet kept flat (ankle torques bounded by the sole, COP 1 cm inside) and an arc swing"
nd_trajectory:
  ros__parameters:
    gait.swing_profile: arc
nd_control:
  ros__parameters:
    cop_limit.left_joints: [l_leg_aky, l_leg_akx]
    cop_limit.right_joints: [r_leg_aky, r_leg_akx]
    cop_limit.sole_x_m: [-0.082, 0.178]
    cop_limit.sole_half_width_m: 0.0624
    cop_limit.margin_m: 0.01
