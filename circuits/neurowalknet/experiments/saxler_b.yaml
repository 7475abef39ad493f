nwn: 1
overlay: saxler_b
description: >
  Saxler (Saxb): left legs on treadmills, right legs stand on force transducers.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 0, 0, 0, 0, 0]
    deaff_only: [0, 0, 0, 0, 0, 0]
    frictW:     [1, 0, 1, 0, 1, 0]
    standL:     [0, 1, 0, 1, 0, 1]
run:
  body: hector
  posture: default    # the authors start Saxler from the default posture (docs/body.md)
  duration: 60
