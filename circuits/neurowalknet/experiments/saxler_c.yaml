nwn: 1
overlay: saxler_c
description: >
  Saxler (Saxc): middle and hind legs on treadmills, front legs stand on force transducers.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 0, 0, 0, 0, 0]
    deaff_only: [0, 0, 0, 0, 0, 0]
    frictW:     [0, 0, 1, 1, 1, 1]
    standL:     [1, 1, 0, 0, 0, 0]
run:
  body: hector
  posture: default    # the authors start Saxler from the default posture (docs/body.md)
  duration: 60
