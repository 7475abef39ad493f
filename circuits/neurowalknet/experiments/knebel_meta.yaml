nwn: 1
overlay: knebel_meta
description: >
  Knebel et al., metathoracic ganglion treated (KnMet). Freeze the joints.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [1, 1, 1, 1, 1, 1]
    deaff_only: [1, 1, 1, 1, 0, 0]
    frictW:     [0, 0, 0, 0, 0, 0]
    standL:     [0, 0, 0, 0, 0, 0]
