nwn: 1
overlay: knebel_meta_deafferented_only
description: >
  The reading of the reference settings' comments for KnMet ("Deaffonly = 1: deafferented but
  no pilo"): only the treated (metathoracic, hind) legs get pilocarpine; front and middle legs
  are deafferented only.  In the reference implementation pilo is 1 for all legs in every Kn
  case (experiments/knebel_meta.yaml); this overlay removes it from the untreated legs.  The
  network has no separate "deafferented" switch: the caller freezes the joints, so those legs
  see a constant posture and their rule-5c inputs stay cut.  Apply instead of (or after)
  experiments/knebel_meta.yaml.
instances:
  params:            # FL FR ML MR HL HR
    pilo:       [0, 0, 0, 0, 1, 1]
    deaff_only: [1, 1, 1, 1, 0, 0]
