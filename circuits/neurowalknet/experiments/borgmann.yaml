nwn: 1
overlay: borgmann
description: >
  Borgmann et al. (Bo07): the front-left leg walks on a treadmill, the other legs are deafferented with pilocarpine. Freeze the other joints.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 1, 1, 1, 1, 1]
    deaff_only: [0, 1, 1, 1, 1, 1]
    frictW:     [1, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
