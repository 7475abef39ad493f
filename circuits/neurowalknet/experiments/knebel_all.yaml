nwn: 1
overlay: knebel_all
description: >
  Knebel et al. (paper Fig 8), all ganglia treated with pilocarpine and deafferented. Freeze the joints (the caller's job).
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [1, 1, 1, 1, 1, 1]
    deaff_only: [0, 0, 0, 0, 0, 0]
    frictW:     [0, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
