# Atlas: harness start (lowered onto the feet, unloaded over 3 s, released at 4.5 s), then stand 20 s;
# the neuro-adaptive controller (five networks, table 8.1) on a load-shared gravity prior.
# atlas_com (which this extends: the same start, harness, IK and controller) with every task constant.
# Baselines: -p nd_control.controller.type:=pd; -p nd_control.nac.prior:=none (model-free).
nd_run:
  ros__parameters:
    extends: atlas_com
    description: "Atlas: harness release, then stand 20 s; NAC + load-shared gravity prior"
    duration_s: 24.5
nd_trajectory:
  ros__parameters:
    feedback.enabled: false            # every task is constant: nothing to feed back
    feedback.hidden: ~
    task.com.curve: constant           # the start's COM, instead of atlas_com's sinusoid (~: key removed)
    task.com.value: [0.043, -0.135, 0.8]
    task.com.mean: ~
    task.com.amplitude: ~
    task.com.hidden: ~
