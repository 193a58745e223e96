# Atlas (thesis 8.5.1), COM z sinusoid, with the thesis's model-free neuro-adaptive controller: atlas_com
# (which this extends: the same start, harness, DNN, IK and gains) without the gravity prior. It stands
# through both periods but tracks the COM to about 1.5 / 0.1 / 1.0 cm (x / y / z RMS) and the torso to
# about 2 deg: the networks learn the legs' load only up to the e-modification's leakage (see README).
nd_run:
  ros__parameters:
    extends: atlas_com
    description: "Atlas COM z sinusoid, two 12 s periods; model-free NAC (no gravity prior)"
nd_control:
  ros__parameters:
    nac.prior: none                    # the thesis's model-free controller
    nac.kappa: 0.1                     # 0.3 leaks too much without a prior (COM x 3.9 cm)
    # the legs learn the robot's weight themselves: 5x the default rates (3000 / 300 chatters and falls)
    nac.groups.left_leg.f: 1000.0
    nac.groups.left_leg.g: 100.0
    nac.groups.right_leg.f: 1000.0
    nac.groups.right_leg.g: 100.0
