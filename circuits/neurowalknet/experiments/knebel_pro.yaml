nwn: 1
overlay: knebel_pro
description: >
  Knebel et al., prothoracic ganglion treated (reference settings KnPro; pilo is 1 for every leg in all Kn cases). The joints are frozen (run: body frozen).
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [1, 1, 1, 1, 1, 1]
    deaff_only: [0, 0, 1, 1, 1, 1]
    frictW:     [0, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
run:
  body: frozen        # deafferented preparation: joints held at the posture of the golden recordings
  posture: default
  duration: 60
