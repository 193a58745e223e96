# Model uncertainty (issue 6): three_link_neuro (which this extends: the same DNN circle, M-ZNN CLIK and
# neuro-adaptive controller, thesis ch. 7.4) on an arm that differs from every node's model: link masses
# +30 %, a 1 kg payload at the tip, joint friction 0.5 N m s/rad + 1 N m. NAC needs no model; compare
# `-p nd_control.controller.type:=computed_torque` (the nominal model; computed_torque.kp / kd are critically
# damped at 10 rad/s) and `:=pd` (the NAC's K_v and Lambda: K_p = K_v Lambda, K_d = K_v).
nd_run:
  ros__parameters:
    extends: three_link_neuro
    description: "ch. 7 under model uncertainty: the simulated arm +30 % mass, 1 kg tip payload, joint friction"
nd_sim_bridge:
  ros__parameters:
    plant.mass_scale: 1.3
    plant.payload_kg: 1.0
    plant.payload_link: ee_link
    plant.viscous_friction_n_m_s: 0.5
    plant.coulomb_friction_n_m: 1.0
