nwn: 1
overlay: knebel_meta
description: >
  Knebel et al., metathoracic ganglion treated (KnMet). The joints are frozen (run: body frozen).
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [1, 1, 1, 1, 1, 1]
    deaff_only: [1, 1, 1, 1, 0, 0]
    frictW:     [0, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
run:
  body: frozen        # deafferented preparation: joints held at the posture of the golden recordings
  posture: default
  duration: 60
