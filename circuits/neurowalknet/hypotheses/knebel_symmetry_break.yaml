nwn: 1
overlay: knebel_symmetry_break
description: >
  Break the left/right symmetry of the deafferented preparation by its initial state.  The
  reference's symmetry-breaking kick (pilo_kick) is the same in every leg, so with a mirror
  symmetric posture contralateral legs stay bit-identical.  Here the levator premotor unit of
  the right legs starts slightly above the left ones' (a per-leg initial value), the smallest
  asymmetry that lets the contralateral phase go where the coupling takes it.  Apply after an
  experiments/knebel_*.yaml overlay.
modules:
  leg:
    add_params:
      lev_pmn_init: 0          # initial value of beta.lev.pmn (mV)
    units:
      override:
        beta.lev.pmn: {init: lev_pmn_init}
instances:
  params:                # FL FR ML MR HL HR
    lev_pmn_init: [0, 1, 0, 1, 0, 1]
