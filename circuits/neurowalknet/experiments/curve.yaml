nwn: 1
overlay: curve
description: >
  Curve walking to the right (paper Fig 6: global velocity 45 mV, theta 75 deg), with the
  reference's per-leg values (curve_* params of hexapod.yaml: inner front leg theta 6,
  outer front leg -2, set points 20/20 and 50/45, local velocities 0.75, 0.35, 0.1).
  The paper's theta values (5 and 0.25 * 5) are hypotheses/curve_paper_theta.yaml.
  One change to the reference's values, a body compensation: the inner front leg's load-AEP
  threshold is 19.98 instead of 20 mV (see below and docs/body.md, deviation 12).
params:
  curve: 1
units:
  override:
    velocity: {init: 45}
# Body compensation, not a hypothesis. FR swings to its alpha set point 20 mV and its swing ends
# on ground contact only when the sensor is strictly above curve_aepload = 20. On the authors'
# robot the angles reach the controller over a 14-bit bus whose readings never sit on 20 mV: the
# reading steps from 19.991 to 20.010 mV while the controller keeps driving the leg, so the
# condition fires. Our PyBullet body passes floats (bus_encoding.enabled: false in
# circuits/bodies/hector.yaml), the sensor converges onto 20.0000 and FR never steps again.
# Lowering FR's threshold by one bus count (2*pi/16384 rad = 0.019 mV of alpha, rounded to
# 0.02) restores the authors' behaviour; with the bus switched on the threshold can stay 20.
instances:
  params:            # FL FR ML MR HL HR
    curve_aepload: [38, 19.98, 32, 32, 20, 32]
run:
  duration: 100       # Fig 6: the first 90 degree turn after about 30 s
  # The authors' robot curved from the default posture (Hector.xml): from it the inner legs step
  # as on their robot (after 20 s: FR 12 swings at 6.74 s, MR 7 at 11.29 s, HR 3; the ODE robot:
  # FR 13-14 at 5.71 s, MR 7 at 11.49 s, HR 3), from `start` FR lags further (10 swings, 7.45 s).
  # docs/body.md, "Curve walking".
  posture: default
