nwn: 1
overlay: curve
description: >
  Curve walking to the right (paper Fig 6: global velocity 45 mV, theta 75 deg), with the
  reference's per-leg values (curve_* params of hexapod.yaml: inner front leg theta 6,
  outer front leg -2, set points 20/20 and 50/45, local velocities 0.75, 0.35, 0.1).
  The paper's theta values (5 and 0.25 * 5) are hypotheses/curve_paper_theta.yaml.
params:
  curve: 1
units:
  override:
    velocity: {init: 45}
run:
  duration: 100       # Fig 6: the first 90 degree turn after about 30 s
