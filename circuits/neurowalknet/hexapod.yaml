nwn: 1
circuit: hexapod
description: >
  neuroWalknet (Schilling & Cruse 2020): six leg controllers (module leg) coupled by the
  interleg coordination rules.  The base circuit reproduces the published 2020 reference
  implementation, forward walking at 30 mV, all experiment switches off.
include:
  - leg.yaml
  - interleg.yaml

dynamics:
  dt: 0.001              # 1 ms neural step
  steps_per_tick: 10     # 10 ms control tick: angles read once, velocities sent once
  cm: 4.5                # default membrane constant (ms)
  range: [0, 50]
  output_range: [0, 50]
  input_cap: 80          # excitatory and inhibitory sums are capped separately

params:
  # walking mode: forward (1,0,0), backward (0,1,0), running (1,0,1)
  forward: 1
  backward: 0
  run: 0
  curve: 0               # curve walking (per-leg curve_* values below)
  ampl: 33               # step amplitude (mV) used by the rule-2c/3c thresholds
  # coordination rule strengths, forward set
  R1a: 1
  R1b: 1
  R2i: 3
  R3i: 1
  R5i: 0.2
  R5iD: 0.2
  R5Pi: 0
  R2cf: 1
  R2cm: 1
  R2ch: 3
  R3cf: 1
  R3ch: 3
  R5c: 0.1
  R5cD: 0.1
  R5ch: 0.1
  R5chD: 0.1
  R5Pc: 0
  # swing prolongation (swing_disturbance.yaml; the reference's disturbance experiment, dead
  # there): slot k holds the first swing of leg number prolong{k}_leg (0: off) that reaches
  # its second half after prolong{k}_after s, for prolong{k}_by s
  prolong1_leg: 0
  prolong1_after: 0
  prolong1_by: 0
  prolong2_leg: 0
  prolong2_after: 0
  prolong2_by: 0
  prolong3_leg: 0
  prolong3_after: 0
  prolong3_by: 0

units:
  # global velocity command (mV); unit vel.in of every leg follows it
  - {name: velocity, kind: input, init: 30, group: velocity, label: global velocity, colour: white}

instances:
  module: leg
  names: [FL, FR, ML, MR, HL, HR]
  params:
    leg_number:        [1, 2, 3, 4, 5, 6]   # how the prolong{k}_leg params name a leg
    o:                 [1, -1, 1, -1, 1, -1]
    h:                 [1, 1, 1, 1, -1, -1]
    alpha_offset:      [-0.5, 0.5, 0, 0, 0, 0]
    offset:            [0.5, 0.5, 0.5, 0.5, 0.75, 0.75]
    aep:               [40, 40, 43, 43, 38, 38]
    pep:               [6, 6, 10, 10, 5, 5]
    aepload:           [38, 38, 32, 32, 32, 32]
    loadthr:           [-1, -1, 0, 0, -2, -2]
    loadsign:          [1, -1, 1, -1, -1, 1]
    gamma_aep:         [30, 30, 40, 40, 45, 45]
    gamma_pep_bw:      [40, 40, 40, 40, 30, 30]
    swing_weight:      [12, 12, 8, 8, 10, 10]
    swing_tau:         [0.0018 * 0.5, 0.0018 * 0.5, 0.0015 * 0.45, 0.0015 * 0.45, 0.0015 * 0.44, 0.0015 * 0.44]
    swing_beta_factor: [1.8, 1.8, 1.4, 1.4, 3.0, 3.0]
    fovel_stance:      [0.00144 * 0.93, 0.00144 * 0.93, 0.00144 * 0.9, 0.00144 * 0.9, 0.00144 * 0.82 * 1, 0.00144 * 0.82 * 1]
    fovel_swing_fw:    [0.00176 * 0.85 * 0.9 * 0.98, 0.00176 * 0.85 * 0.9 * 0.98, 0.00176, 0.00176, 0.00176 * 0.7, 0.00176 * 0.7]
    fovel_swing_bw:    [0.00176 * 0.85 * 0.9 * 0.98 * 1.15, 0.00176 * 0.85 * 0.9 * 0.98 * 1.15, 0.00176 * 0.75, 0.00176 * 0.75, 0.00176 * 0.7 * 1.23, 0.00176 * 0.7 * 1.23]
    cpg_freq:          [1, 1, 0.8, 0.9, 1, 1]
    shift_hind:        [0, 0, 0, 0, 1, 1]
    # experiment flags (experiments/*.yaml set them)
    pilo:              [0, 0, 0, 0, 0, 0]
    deaff_only:        [0, 0, 0, 0, 0, 0]
    frictW:            [0, 0, 0, 0, 0, 0]
    standL:            [0, 0, 0, 0, 0, 0]
    standL_alpha:      [31, 31, 31, 31, 31, 31]
    standL_beta:       [26, 26, 29, 29, 29, 29]
    standL_gamma:      [31, 31, 34, 34, 33, 33]
    # curve walking to the right (FR, MR, HR inner legs)
    curve_alpha_sp:    [50, 20, 50, 50, 50, 50]
    curve_gamma_sp:    [45, 20, 40, 40, 45, 45]
    curve_theta:       [-5 * 0.4, 5 + 1, 0, 0, 0, 0]
    curve_vellocal:    [1, 0.75, 1, 0.35, 1, 0.1]
    curve_aepload:     [38, 20, 32, 32, 20, 32]
    curve_gamma_pep:   [0, 1, 0, 0, 0, 0]
    # running
    run_w_pro:         [0.23 * 0.85, 0.35 * 1.4, 0.27 * 1.35, 0.22 * 1.3 * 1.2, 0.2 * 1.15, 0.21 * 1.05]
    run_w_ret:         [1.2 * 0.57 * 0.85, 1.8 * 0.55 * 1.4, 0.8 * 0.6 * 1.35 * 1.5, 1.0 * 0.55 * 1.3, 1.1 * 0.6 * 1.15, 1.1 * 0.6 * 1.05]
    run_w_lev:         [2.3 * 2, 2.8 * 4, 2.5 * 4, 2.5 * 4, 3.5 * 1.5, 3.5 * 1.8]
    run_w_dep:         [1.33 * 5, 1.4 * 10, 1.33 * 10, 1.33 * 10, 1.4 * 5, 1.33 * 5]
    run_w_flex:        [0.3, 0.31, 0.22, 0.21, 0.17, 0.18]
    run_w_ext:         [0.26, 0.6, 0.42, 0.45, 0.35, 0.38]
    run_startup:       [200, 400, 420, 210, 220, 410]

recordings:
  module: leg
  swing: swing
  # motor neurons by channel name: mn[t, leg, k] is the k-th entry (the analysis reads the names)
  mn:
    protractor: alpha.pro.mn
    retractor: alpha.ret.mn
    levator: beta.lev.mn
    depressor: beta.dep.mn
    flexor: gamma.flex.mn
    extensor: gamma.ext.mn

run:
  velocity_input: velocity   # the global input that --velocity (and a run's velocity setting) drives
  body: hector
  posture: start       # the paper's starting posture (docs/body.md, deviation 15)
  duration: 30
