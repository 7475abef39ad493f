nwn: 1
overlay: fig3_10mV
description: >
  Paper Fig 3G: slow walking at 10 mV with the first swing of the right middle leg
  deliberately prolonged (the paper: "disturbance of MR at about 8-11 s"), which there lets a
  stable pentapod emerge quickly.  Slot 1 of swing_disturbance.yaml holds MR's first swing
  (its first after t = 0) for 3 s.
params:
  prolong1_leg: 4          # leg_number of MR
  prolong1_after: 0
  prolong1_by: 3
units:
  override:
    velocity: {init: 10}
run:
  duration: 80            # as the paper's footfall plots
