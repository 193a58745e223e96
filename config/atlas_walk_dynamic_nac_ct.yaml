# atlas_walk_dynamic_nac with the robot's contact-consistent inverse dynamics as the NAC's model term
# (nd_control.contact_dynamics, as atlas_walk_dynamic_ct's feedforward: the support foot fixed, the base's
# load shared by the feet in contact): tau = NAC + ID(q, q', q_d''), each leg's network gated off while its
# foot is down. The thesis's controller stays the joint controller and walks as cleanly as the PD on the
# same model (README, "Dynamic walking": computed torque on the robot's feet).
nd_run:
  ros__parameters:
    extends: atlas_walk_dynamic_nac
    description: "atlas_walk_dynamic_nac with the contact-consistent inverse dynamics as the NAC's prior"
nd_control:
  ros__parameters:
    nac.prior: contact_dynamics
