nwn: 1
overlay: saxler_a
description: >
  Saxler (Saxa): front and middle legs on treadmills, hind legs stand on force transducers.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 0, 0, 0, 0, 0]
    deaff_only: [0, 0, 0, 0, 0, 0]
    frictW:     [1, 1, 1, 1, 0, 0]
    standL:     [0, 0, 0, 0, 1, 1]
run:
  body: hector
  posture: default    # the authors start Saxler from the default posture (docs/body.md)
  duration: 60
