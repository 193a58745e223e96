# Atlas PD gains at dt = 1 ms: nominal Kp 1000 N m/rad, Kd 50 N m s/rad,
# capped per joint by the effective inertia I = 1/(M^-1)_jj at the start configuration (nd_control.joint_gains):
# Kp <= (0.5/dt)^2 I, Kd <= 0.5 I/dt. Chatter sets in near Kd dt/I = 1.5 (wrists first).
atlas_pd_gains:
  joint_names: [back_bkz, back_bky, back_bkx, l_arm_shy, l_arm_shx, l_arm_ely, l_arm_elx, l_arm_wry, l_arm_wrx, neck_ry, r_arm_shy, r_arm_shx, r_arm_ely, r_arm_elx, r_arm_wry, r_arm_wrx, l_leg_hpz, l_leg_hpx, l_leg_hpy, l_leg_kny, l_leg_aky, l_leg_akx, r_leg_hpz, r_leg_hpx, r_leg_hpy, r_leg_kny, r_leg_aky, r_leg_akx]
  kp: [1000, 1000, 1000, 1000, 1000, 1000, 1000, 639.9, 1000, 1000, 1000, 1000, 1000, 1000, 639.9, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000, 1000]
  kd: [50, 50, 50, 50, 50, 8.977, 23.11, 1.28, 4.492, 6.739, 50, 50, 8.981, 23.11, 1.28, 4.492, 44.07, 50, 50, 50, 5.766, 2.728, 44.06, 50, 50, 50, 5.765, 2.728]
  # per joint, with the effective inertia (kg m^2) the caps used:
  table:
    back_bkz: {kp: 1000, kd: 50, inertia: 0.1594}
    back_bky: {kp: 1000, kd: 50, inertia: 0.2198}
    back_bkx: {kp: 1000, kd: 50, inertia: 0.3437}
    l_arm_shy: {kp: 1000, kd: 50, inertia: 0.163}
    l_arm_shx: {kp: 1000, kd: 50, inertia: 0.2957}
    l_arm_ely: {kp: 1000, kd: 8.977, inertia: 0.01795}
    l_arm_elx: {kp: 1000, kd: 23.11, inertia: 0.04623}
    l_arm_wry: {kp: 639.9, kd: 1.28, inertia: 0.002559}
    l_arm_wrx: {kp: 1000, kd: 4.492, inertia: 0.008985}
    neck_ry: {kp: 1000, kd: 6.739, inertia: 0.01348}
    r_arm_shy: {kp: 1000, kd: 50, inertia: 0.1636}
    r_arm_shx: {kp: 1000, kd: 50, inertia: 0.2957}
    r_arm_ely: {kp: 1000, kd: 8.981, inertia: 0.01796}
    r_arm_elx: {kp: 1000, kd: 23.11, inertia: 0.04623}
    r_arm_wry: {kp: 639.9, kd: 1.28, inertia: 0.00256}
    r_arm_wrx: {kp: 1000, kd: 4.492, inertia: 0.008985}
    l_leg_hpz: {kp: 1000, kd: 44.07, inertia: 0.08814}
    l_leg_hpx: {kp: 1000, kd: 50, inertia: 0.3109}
    l_leg_hpy: {kp: 1000, kd: 50, inertia: 0.1284}
    l_leg_kny: {kp: 1000, kd: 50, inertia: 0.1562}
    l_leg_aky: {kp: 1000, kd: 5.766, inertia: 0.01153}
    l_leg_akx: {kp: 1000, kd: 2.728, inertia: 0.005457}
    r_leg_hpz: {kp: 1000, kd: 44.06, inertia: 0.08811}
    r_leg_hpx: {kp: 1000, kd: 50, inertia: 0.3109}
    r_leg_hpy: {kp: 1000, kd: 50, inertia: 0.1287}
    r_leg_kny: {kp: 1000, kd: 50, inertia: 0.1564}
    r_leg_aky: {kp: 1000, kd: 5.765, inertia: 0.01153}
    r_leg_akx: {kp: 1000, kd: 2.728, inertia: 0.005457}
