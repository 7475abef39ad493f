nwn: 1
overlay: mirror_tetrapod
description: >
  Paper Fig 4: the mirror-image tetrapod at 15 mV.  Undisturbed, the walk settles in the
  version D1+D2 (HL+MR and ML+FR swing together).  The paper prolongs one swing of MR after
  about 15 s; in this model no prolongation of an MR swing switches the version at 15 mV
  (1, 4 or 7 s after 8 or 14 s, see docs/experiments.md), but holding HL's first swing after
  14 s (it begins at 23 s and is held from 24.1 s) for 7 s does: from about 43 s on the walk
  is in D3+D4 (HR+ML and MR+FL) and stays there (checked to 120 s).  The paper's own
  disturbance is this file with --set prolong1_leg=4.
params:
  prolong1_leg: 5          # leg_number of HL
  prolong1_after: 14
  prolong1_by: 7
units:
  override:
    velocity: {init: 15}
run:
  duration: 120
  analysis: {t_start: 45}   # after the switch (about 43 s)
