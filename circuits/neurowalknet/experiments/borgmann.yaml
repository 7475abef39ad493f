nwn: 1
overlay: borgmann
description: >
  Borgmann et al. (Bo07): the front-left leg walks on a treadmill, the other legs are deafferented with pilocarpine. Runs on Hector: FL steps on its treadmill while the circuit keeps the pilocarpine legs still.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 1, 1, 1, 1, 1]
    deaff_only: [0, 1, 1, 1, 1, 1]
    frictW:     [1, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
run:
  body: hector        # FL walks on the treadmill; the circuit, not the body, holds the other legs
  posture: default    # the authors start Borgmann from the default posture (docs/body.md)
  duration: 60
