# Atlas walks dynamically (beyond the thesis: its future work 2): 10 steps of 0.20 m at 1.5 s per step
# (1.0 s single + 0.5 s double support), 5 cm swing-foot lift. The COM is the linear inverted
# pendulum's under ZMP preview control (Kajita 2003) over the footstep plan, so the ZMP, not the COM,
# stays over the support sole: the DNN learns the steady gait cycle (feet and COM, in the frame moving
# at the walking speed) and the analytic start from rest and stop are added around it
# (nd_trajectory.gait, README "Dynamic walking"). Same four nodes as atlas_walk_gait1; legs, ankles
# and back stiffer (K_p 5000), PD + the contact-phase gravity prior as the joint controller.
nd_run:
  ros__parameters:
    extends: atlas_walk_gait1
    description: "Atlas walks dynamically: 10 steps of 0.20 m at 1.5 s per step, COM from ZMP preview control, DNN gait, PD + gravity prior"
    duration_after_walk_s: 1.0
nd_sim_bridge:
  ros__parameters:
    # the start stance for 0.20 m steps (python bench/atlas_walk_start.py --step 0.2)
    robot.base_position_m: [-0.052242021526671664, 0.0015820099859883696, 0.8232352757811364]
    robot.base_orientation_xyzw: [0.0036924239904968037, -0.07903989737256988, -0.0007629754349720813, 0.9968643230133645]
    robot.initial_positions: {back_bkz: 0.000949, back_bky: 0.158247, back_bkx: -0.007333, l_arm_shy: 0.000261,
                              l_arm_shx: -1.301324, l_arm_ely: 0.300012, l_arm_elx: 0.49929, l_arm_wry: 0.200003,
                              l_arm_wrx: -0.000112, neck_ry: -8.7e-05, r_arm_shy: 0.000258, r_arm_shx: 1.301379,
                              r_arm_ely: 0.300015, r_arm_elx: -0.499274, r_arm_wry: 0.200003, r_arm_wrx: 0.000114,
                              l_leg_hpz: -0.007444, l_leg_hpx: 0.052547, l_leg_hpy: -0.593469, l_leg_kny: 1.171875,
                              l_leg_aky: -0.419936, l_leg_akx: -0.060545, r_leg_hpz: 0.012362, r_leg_hpx: -0.07139,
                              r_leg_hpy: -0.268709, r_leg_kny: 1.098581, r_leg_aky: -0.671214, r_leg_akx: 0.064962}
nd_trajectory:
  ros__parameters:
    walk.touchdown_timeout_s: 0.2
    gait.com_model: zmp_preview
    gait.step_length_m: 0.20
    gait.swing_height_m: 0.05
    gait.step_period_s: 1.5
    gait.double_support_fraction: 0.3333333333333333
    gait.lift_fraction: 0.3
    gait.lower_fraction: 0.3
    gait.lead_s: 1.6
    gait.settle_s: 1.5
nd_control:
  ros__parameters:
    # PD + the contact-phase gravity prior: the model-free NAC at the same stiffness falls in the 4th step
    # (README, "Dynamic walking": the controllers side by side)
    controller.type: pd
    # legs and back K_p 5000 (the notes' prototype: 4000-5000 walks at this pace, 3000 and 6000 fall),
    # the ankles too: capped at K_d / 0.002 s (bench/atlas_walk_start.py --step 0.2) they fall in the 2nd step
    pd.kp: {back_bkz: 5000.0, back_bky: 5000.0, back_bkx: 5000.0, l_arm_shy: 1000.0, l_arm_shx: 1000.0, l_arm_ely: 1000.0,
            l_arm_elx: 1000.0, l_arm_wry: 639.858, l_arm_wrx: 1000.0, neck_ry: 1000.0, r_arm_shy: 1000.0, r_arm_shx: 1000.0,
            r_arm_ely: 1000.0, r_arm_elx: 1000.0, r_arm_wry: 639.867, r_arm_wrx: 1000.0, l_leg_hpz: 5000.0,
            l_leg_hpx: 5000.0, l_leg_hpy: 5000.0, l_leg_kny: 5000.0, l_leg_aky: 5000.0, l_leg_akx: 5000.0,
            r_leg_hpz: 5000.0, r_leg_hpx: 5000.0, r_leg_hpy: 5000.0, r_leg_kny: 5000.0, r_leg_aky: 5000.0,
            r_leg_akx: 5000.0}
    # the NAC at the same stiffness (K_v Lambda = K_p; K_v as atlas_com's) for -p nd_control.controller.type:=nac
    nac.lambda: {back_bkz: 100.0, back_bky: 100.0, back_bkx: 100.0, l_arm_shy: 20.0, l_arm_shx: 20.0, l_arm_ely: 111.403,
                 l_arm_elx: 43.275, l_arm_wry: 500.0, l_arm_wrx: 222.612, neck_ry: 148.44, r_arm_shy: 20.0,
                 r_arm_shx: 20.0, r_arm_ely: 111.37, r_arm_elx: 43.269, r_arm_wry: 500.0, r_arm_wrx: 222.612,
                 l_leg_hpz: 113.451, l_leg_hpx: 100.0, l_leg_hpy: 100.0, l_leg_kny: 100.0, l_leg_aky: 867.0,
                 l_leg_akx: 1833.0, r_leg_hpz: 113.489, r_leg_hpx: 100.0, r_leg_hpy: 100.0, r_leg_kny: 100.0,
                 r_leg_aky: 867.0, r_leg_akx: 1833.0}
    # the stance ankles damped by their measured load (as atlas_walk_gait1_fast): at K_p 5000 the body
    # otherwise rocks on the stance ankle, whose own K_d is capped by the foot's inertia
    stance_damping.left_joints: [l_leg_aky, l_leg_akx]
    stance_damping.right_joints: [r_leg_aky, r_leg_akx]
    stance_damping.kd: [30.0]
    stance_damping.full_load_n: 900.0
