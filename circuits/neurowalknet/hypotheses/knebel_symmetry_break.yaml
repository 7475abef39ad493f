nwn: 1
overlay: knebel_symmetry_break
description: >
  Break the left/right symmetry of the deafferented preparation by its initial state.  The
  reference's symmetry-breaking kick (pilo_kick) is the same in every leg, so with a mirror
  symmetric posture contralateral legs stay bit-identical and in phase.  Here the levator
  premotor unit of the right legs starts at 40 mV instead of 0 (a per-leg initial value; nothing
  else changes).  The in-phase state of KnMet is only weakly unstable: a 1 mV offset needs about
  90 s to grow, 40 mV breaks it within two cycles.  Apply after an experiments/knebel_*.yaml
  overlay.
modules:
  leg:
    add_params:
      lev_pmn_init: 0          # initial value of beta.lev.pmn (mV)
    units:
      override:
        beta.lev.pmn: {init: lev_pmn_init}
instances:
  params:                # FL FR ML MR HL HR
    lev_pmn_init: [0, 40, 0, 40, 0, 40]
