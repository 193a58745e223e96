# atlas_walk_dynamic_cop with a model-based joint controller: the PD's gains in torque on top of the robot's
# contact-consistent inverse dynamics as feedforward (tau = ID(q, q', q_d'') + K_p e + K_d e';
# nd_control.contact_dynamics: the support foot fixed, the base's load shared by the feet in contact with the
# load sharing's wrenches). Feedback linearisation through the same model (computed_torque.feedback:
# acceleration) falls at the first lift-off: its stiffness on a joint is K_p times the joint's inertia, and a
# swing foot's ankle has 0.01 kg m^2. The joint-space model of the robot in the air as the feedforward falls in
# the 6th step. README, "Dynamic walking": computed torque on the robot's feet.
nd_run:
  ros__parameters:
    extends: atlas_walk_dynamic_cop
    description: "atlas_walk_dynamic_cop with the PD on top of the contact-consistent inverse dynamics (computed torque's model as feedforward)"
nd_control:
  ros__parameters:
    controller.type: computed_torque
    computed_torque.dynamics: contact_consistent
    computed_torque.feedback: pd
