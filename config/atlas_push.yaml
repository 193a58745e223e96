# Atlas walks and is pushed (beyond the thesis: its future work 2, push recovery): atlas_walk_dynamic_nac_ct's
# walk (10 steps of 0.20 m at 1.5 s per step, the NAC as the joint controller on the contact-consistent inverse
# dynamics as its prior) with three 0.1 s pushes of 10 N s on the pelvis (a constant world-frame force at its
# COM), each at a gait phase, not a time (perturbation.push.<name>.after: the contact event of a foot, so the
# pushes hit the same phases under any controller, whose steps drift apart in time): lateral (+y, to the left)
# at mid-swing of the 5th step (the right foot's lift-off after 13 s, + half its 1.0 s swing), lateral (-y) in
# the middle of the double support after the 7th step (the right foot's touchdown after 16 s, + half the 0.5 s
# double support), and sagittal (+x, forward) at mid-swing of the 8th step (the left foot's lift-off after
# 19.5 s). Nothing in the graph reacts to a push but the joint controller (the IK's balance feedback is opt-in:
# README, "Dynamic walking"). The PD on the same model instead (atlas_walk_dynamic_ct's controller):
# -p nd_control.controller.type:=computed_torque -p nd_control.computed_torque.dynamics:=contact_consistent
# -p nd_control.computed_torque.feedback:=pd (README: the push tables).
nd_run:
  ros__parameters:
    extends: atlas_walk_dynamic_nac_ct
    description: "Atlas walks (atlas_walk_dynamic_nac_ct: the NAC) and is pushed on the pelvis at three gait phases: +y mid-swing, -y mid double support, +x mid-swing, 10 N s each"
nd_sim_bridge:
  ros__parameters:
    perturbation.push.lateral_swing.link: pelvis
    perturbation.push.lateral_swing.time_s: 13.0
    perturbation.push.lateral_swing.after: lift_off
    perturbation.push.lateral_swing.contact_link: r_foot
    perturbation.push.lateral_swing.delay_s: 0.5
    perturbation.push.lateral_swing.duration_s: 0.1
    perturbation.push.lateral_swing.force_n: [0.0, 100.0, 0.0]      # 10 N s
    perturbation.push.lateral_double_support.link: pelvis
    perturbation.push.lateral_double_support.time_s: 16.0
    perturbation.push.lateral_double_support.after: touchdown
    perturbation.push.lateral_double_support.contact_link: r_foot
    perturbation.push.lateral_double_support.delay_s: 0.25
    perturbation.push.lateral_double_support.duration_s: 0.1
    perturbation.push.lateral_double_support.force_n: [0.0, -100.0, 0.0]   # 10 N s
    perturbation.push.sagittal_swing.link: pelvis
    perturbation.push.sagittal_swing.time_s: 19.5
    perturbation.push.sagittal_swing.after: lift_off
    perturbation.push.sagittal_swing.contact_link: l_foot
    perturbation.push.sagittal_swing.delay_s: 0.5
    perturbation.push.sagittal_swing.duration_s: 0.1
    perturbation.push.sagittal_swing.force_n: [100.0, 0.0, 0.0]     # 10 N s
