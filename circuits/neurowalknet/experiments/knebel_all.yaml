nwn: 1
overlay: knebel_all
description: >
  Knebel et al. (paper Fig 8), all ganglia treated with pilocarpine and deafferented. The joints are frozen (run: body frozen).
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [1, 1, 1, 1, 1, 1]
    deaff_only: [0, 0, 0, 0, 0, 0]
    frictW:     [0, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
run:
  body: frozen        # deafferented preparation: joints held at the posture of the golden recordings
  posture: default
  duration: 60
