nwn: 1
overlay: disturbance
description: >
  Swing disturbance of the middle-left leg, the reference's settings made alive: its first
  swing that reaches its second half after 3 s (the reference's step 3000) is held there for
  0.2 s (the reference has duration 0, i.e. dead code).  The mechanism is
  swing_disturbance.yaml; any leg, onset and duration can be set the same way with --set.
params:
  prolong1_leg: 3          # leg_number of ML
  prolong1_after: 3
  prolong1_by: 0.2
