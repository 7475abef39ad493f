nwn: 1
overlay: disturbance
description: >
  Swing disturbance of the middle-left leg: after step 3000, the protractor and depressor
  motor neurons of a swing in the rear half are silenced for 200 steps.  Dead code in the
  reference (duration 0); a simplified window (see docs/circuits.md), unverified.
params:
  disturb_duration: 200
instances:
  params:
    disturb: [0, 0, 1, 0, 0, 0]
