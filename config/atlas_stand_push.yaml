# Atlas standing, pushed: atlas_stand (harness release at 4.5 s, NAC + load-shared gravity prior, every
# task constant) with two scripted pushes on the pelvis (a constant world-frame force at its COM for
# 0.1 s): lateral (+y, to the left) at 5.5 s and sagittal (+x, forward) at 8.0 s; 2.5 s after each
# to show whether the robot stays up. Nothing in the graph reacts to a push but the joint-space
# controller's tracking: no balance or stepping strategy. Pushes while walking: atlas_push.
# One push at a time, e.g. the sagittal one alone at 5.5 s with 30 N s:
#   nd run atlas_stand_push --duration 8 -p nd_sim_bridge.perturbation.push.lateral.time_s:=100
#     -p nd_sim_bridge.perturbation.push.sagittal.time_s:=5.5
#     -p nd_sim_bridge.perturbation.push.sagittal.force_n:=[300.0,0.0,0.0]
# Baselines: -p nd_control.controller.type:=pd (PD + gravity), or :=computed_torque with
#   -p nd_control.computed_torque.gravity_model:=load_shared (README: the push table, bench/atlas_stand_push.py).
nd_run:
  ros__parameters:
    extends: atlas_stand
    description: "Atlas stands and is pushed on the pelvis (lateral at 5.5 s, sagittal at 8 s); NAC + load-shared gravity prior"
    duration_s: 10.5
nd_sim_bridge:
  ros__parameters:
    contacts.report_other: true        # a fall: any other link on the ground
    perturbation.push.lateral.link: pelvis
    perturbation.push.lateral.time_s: 5.5
    perturbation.push.lateral.duration_s: 0.1
    perturbation.push.lateral.force_n: [0.0, 200.0, 0.0]     # 20 N s
    perturbation.push.sagittal.link: pelvis
    perturbation.push.sagittal.time_s: 8.0
    perturbation.push.sagittal.duration_s: 0.1
    perturbation.push.sagittal.force_n: [200.0, 0.0, 0.0]    # 20 N s
