# atlas_walk_dynamic_cop with the neuro-adaptive controller (thesis ch. 7) as the joint controller: the five
# networks of atlas_com (K_v Lambda = K_p of the PD, the same learning rates), each leg's network faded out,
# output and learning, while its foot is on the ground (nd_control.stance_gate): a swinging leg is the
# fully actuated chain the NAC is made for; a stance leg carries the body through the sole, and a learned
# term on its balance error acts like an integrator on an inverted pendulum (without the gate the NAC falls
# within 2-5 steps at every learning rate tried). README, "Dynamic walking": the NAC as the walking controller.
# Under a +y 10 N s push in mid double support it falls (the legs' learned torque, a few N m, tips it); with the legs
# learning at F 4, G 1 (-p nd_control.nac.groups.left_leg.f:=4.0 -p nd_control.nac.groups.left_leg.g:=1.0, the
# same for right_leg) it survives every 10 N s lateral row, with the torso at 3.44 deg max unpushed (3.04 here).
nd_run:
  ros__parameters:
    extends: atlas_walk_dynamic_cop
    description: "atlas_walk_dynamic_cop with the NAC as the joint controller, each leg's network gated off while its foot is down"
nd_control:
  ros__parameters:
    controller.type: nac
    nac.groups.left_leg.stance_contact: l_foot
    nac.groups.right_leg.stance_contact: r_foot
    nac.stance_gate_ramp_s: 0.1
