# The paper's figures as data: `nwn figures` reads this file.
#
# Per figure id: a title and a caption (our wording of what the paper's figure shows), the
# family of Python code that draws and checks it (nwn/figures/<family>.py), its runs and the
# values its claims compare against. A run is an experiment overlay (experiments/NAME.yaml) at
# a velocity for a duration on a body, or `ref: <figure>/<run>` to share another figure's run
# (it is simulated once, under runs/<owner figure>/<run>/). `window_last` is the analysed
# window (the last S seconds of each run), `show_last` the plotted span. Velocities are the
# paper's velocity-neuron inputs in mV (Schilling & Cruse 2020, Results and legends).
# `wording` is how a family's claims read: `claim` (the sentence), and where they are words,
# `paper` and `tolerance`; `note` is added when the claim fails; `item` is one entry of a list
# claim ({items}), entries and list values joined with `join` (default ", "). The family fills
# {places} with what it measured and with the figure's claim parameters.
nwn_figures: 1
description: Schilling & Cruse (2020), Figs 3-10 and S2-S4, regenerated from the circuit.
quick_duration: 6

figures:
  fig3:
    title: "Fig 3: forward walking at eight velocities"
    caption: >-
      Footfall patterns (black: swing) of forward walking from the paper's start posture, the
      last 80 s of each run, velocity neuron at 50, 40, 30, 25, 20, 15, 10 and 8 mV. The paper
      calls 50 and 40 mV tripod, 30 to 15 mV tetrapod and 10 and 8 mV pentapod; the walk gets
      faster with the velocity input. The 10 and 8 mV panels are the ends of the 240-s runs of
      S3.
    family: walking
    window_last: 40     # the slow walks (10, 8 mV) step too rarely for 40 s: 120 s
    show_last: 80
    runs:
      - {name: v50, velocity: 50, duration: 80, label: "A  50 mV"}
      - {name: v40, velocity: 40, duration: 80, label: "B  40 mV"}
      - {name: v30, velocity: 30, duration: 80, label: "C  30 mV"}
      - {name: v25, velocity: 25, duration: 80, label: "D  25 mV"}
      - {name: v20, velocity: 20, duration: 80, label: "E  20 mV"}
      - {name: v15, velocity: 15, duration: 80, label: "F  15 mV"}
      - {name: v10, experiment: fig3_10mV, duration: 80, window_last: 60,
         label: "G  10 mV, the first MR swing prolonged by 3 s"}
      - {name: v8, ref: s3/v8, label: "H  8 mV (last 80 s of 240 s)", window_last: 120}
    claims:
      gait: {v50: tripod, v40: tripod, v30: tetrapod, v25: tetrapod, v20: tetrapod, v15: tetrapod,
             v10: pentapod, v8: pentapod}
      speed_order: [v8, v10, v15, v20, v25, v30, v40, v50]

  fig4:
    title: "Fig 4: the two mirror-image tetrapods at 15 mV"
    caption: >-
      Footfall patterns at 15 mV. Upper: the undisturbed walk of Fig 3F. Lower: the same start
      with one swing prolonged, ending in the mirror-image tetrapod (the paper prolongs a swing
      of the right middle leg after about 15 s; in this model only a held hind-leg swing
      switches the version, see docs/experiments.md). In one version the diagonal pairs HL+MR and ML+FR swing together
      (D1+D2), in the other HR+ML and MR+FL (D3+D4); the contralateral phase differs from 0.5
      (about 0.3 or 0.7), mirrored between the versions.
    family: mirror
    window_last: 40
    show_last: 120
    runs:
      - {name: undisturbed, ref: fig3/v15, label: "A  15 mV, undisturbed"}
      - {name: mirror, experiment: mirror_tetrapod, duration: 120,
         label: "A  15 mV, HL swing held for 7 s after 14 s (mirror_tetrapod)"}
    claims:
      versions: ["D1+D2", "D3+D4"]
      min_synchrony: 0.7          # every pair of a version swings together in this fraction of swings
      contralateral_sum: 1.0      # the two versions' contralateral phases p and 1 - p
      contralateral_tolerance: 0.1
    wording:
      both_versions:
        claim: "both mirror versions at 15 mV: {items}"
        item: "{version} ({pairs})"
        join: " and "
        tolerance: "every pair's synchrony ≥ {min_synchrony}"
      one_version:
        claim: "{run}: walks one tetrapod version"
        paper: "one of {names}"
        join: " / "
        tolerance: "every pair's synchrony ≥ {min_synchrony}"
      mirror:
        claim: "contralateral phases of the two versions mirror each other (sum {contralateral_sum}, neither {mirror_point})"

  fig5:
    title: "Fig 5: lag 3L1 against period"
    caption: >-
      Time from the swing onset of a hind leg to the next swing onset of the ipsilateral front
      leg (3L1), against the step period, for every forward velocity of Fig 3 and S2 (labels:
      velocity input, mV); dashed: slope 1. As in Graham's stick insect data, 3L1 grows with the
      period.
    family: lag
    window_last: 40
    runs:
      - {name: v50, ref: fig3/v50}
      - {name: v45, ref: s2/v45}
      - {name: v40, ref: fig3/v40}
      - {name: v37.5, ref: s2/v37.5}
      - {name: v35, ref: s2/v35}
      - {name: v32.5, ref: s2/v32.5}
      - {name: v30, ref: fig3/v30}
      - {name: v25, ref: fig3/v25}
      - {name: v20, ref: fig3/v20}
      - {name: v15, ref: fig3/v15}
      - {name: v12.5, ref: s2/v12.5}
      - {name: v10, ref: s3/v10, window_last: 120}
      - {name: v8, ref: s3/v8, window_last: 120}
    claims:
      min_spearman: 0.9

  fig6:
    title: "Fig 6: negotiating a curve"
    caption: >-
      Curve walking to the right at 45 mV (theta 75 deg), 100 s. Left: the body path seen from
      above with a fitted circle. Middle: foot positions during stance in the body frame
      (front up) from 50 to 100 s; right: the same for straight walking at 45 mV. Below: the
      footfall pattern. The paper: a 90 deg turn takes about 30 s, the radius is about 0.8 body
      lengths, every leg steps and the inner legs step with longer periods.
    family: turning
    show_last: 100
    runs:
      - {name: turn, experiment: curve, duration: 100, label: "B  curve walking, 45 mV"}
      - {name: straight, ref: s2/v45}
    claims:
      window: [50, 100]
      turn_deg: 90
      turn_time: 30
      turn_tolerance: 10
      radius_body_lengths: 0.8
      radius_tolerance: 0.3
      min_steps: 2

  fig7:
    title: "Fig 7: backward walking"
    caption: >-
      Footfall patterns of backward walking at 50, 40, 30 and 20 mV (80 s from the start
      posture). The paper: after a few steps the patterns are stable, and on each side the
      swings follow one another hind, middle, front, as in Carausius.
    family: walking
    window_last: 40
    show_last: 80
    runs:
      - {name: b50, experiment: backward, velocity: 50, duration: 80, label: "A  50 mV"}
      - {name: b40, experiment: backward, velocity: 40, duration: 80, label: "B  40 mV"}
      - {name: b30, experiment: backward, velocity: 30, duration: 80, label: "C  30 mV"}
      - {name: b20, experiment: backward, velocity: 20, duration: 80, label: "D  20 mV"}
    claims:
      sequence: [b50, b40, b30, b20]
      sequence_tolerance: 0.1

  fig8:
    title: "Fig 8: deafferented preparations (Knebel et al.)"
    caption: >-
      Depressor motor neurons above 0 mV (black), every joint frozen and the pilocarpine drive
      on, the last 75 s of 150-s runs. A: all ganglia treated; B: only the prothoracic; C: only
      the mesothoracic; D: only the metathoracic. The paper: in A-C all six hemiganglia burst in
      phase, in D ipsilateral legs stay in phase and contralateral ones burst in anti-phase;
      period about 5 s, levator : depressor duration about 1 : 2.
    family: deafferented
    window_last: 75
    show_last: 75
    runs:
      - {name: knebel_all, experiment: knebel_all, body: frozen, duration: 150, label: "A  all ganglia treated"}
      - {name: knebel_pro, experiment: knebel_pro, body: frozen, duration: 150, label: "B  prothoracic ganglion treated"}
      - {name: knebel_meso, experiment: knebel_meso, body: frozen, duration: 150, label: "C  mesothoracic ganglion treated"}
      - {name: knebel_meta, experiment: knebel_meta, body: frozen, duration: 150, label: "D  metathoracic ganglion treated"}
    claims:
      channel: depressor
      threshold: 0
      in_phase: [knebel_all, knebel_pro, knebel_meso]
      antiphase: knebel_meta
      antiphase_phases: {ipsilateral: 0.0, contralateral: 0.5}
      phase_tolerance: 0.1
      # phase-locked: every leg's phase concentration to FL at least this, and the legs' burst
      # periods within this fraction of each other (a drifting pair's mean phase means nothing)
      lock_concentration: 0.9
      lock_period_spread: 0.001
      period: 5
      period_tolerance: 1
      lev_dep: 0.5
      lev_dep_tolerance: 0.15
    wording:
      in_phase:
        claim: "{run}: all six hemiganglia burst in phase"
        paper: in phase
        tolerance: "every leg within {phase_tolerance} cycle of {reference}, phase-locked"
      antiphase:
        claim: "{run}: ipsilateral legs in phase, contralateral legs in anti-phase (Fig 8D)"
        tolerance: "{phase_tolerance}, phase-locked"
      period:
        claim: "{channel} burst period about {period} s"
        note: "documented in docs/experiments.md: 6.5-6.8 s"
      lev_dep:
        claim: "levator : depressor duration about 1 : 2"
    notes: >-
      docs/experiments.md (Fig 8 section): the authors' settings keep pilocarpine on in every
      leg; treating only the metathoracic ganglion cuts the in-phase contralateral inputs of the
      front and middle legs, and the sides lock at a contralateral phase of about 0.36, not 0.5.

  fig9:
    title: "Fig 9: one walking leg, the others deafferented (Borgmann et al.)"
    caption: >-
      The left front leg walks on a treadmill (30 mV) while the other legs are deafferented and
      driven with pilocarpine; black: retractor motor neurons above 0 mV, last 40 s of 60 s.
      The paper: the ipsilateral legs burst in phase with the stance of the walking leg and at
      its period; the contralateral legs burst in phase with each other.
    family: one_leg_walking
    window_last: 40
    show_last: 40
    runs:
      - {name: v30, experiment: borgmann, body: hector, velocity: 30, duration: 60, label: "30 mV"}
    claims:
      channel: retractor
      threshold: 0
      walking_leg: FL
      ipsilateral: [ML, HL]
      contralateral: [FR, MR, HR]
      phase_tolerance: 0.15
      period_tolerance: 0.1
      min_concentration: 0.8      # contralateral legs in phase: phase concentration at least this
    wording:
      ipsilateral:
        claim: "{run}: {ipsilateral} retractors in phase with {walking_leg} stance, at its period"
        paper: in phase, same period
      contralateral:
        claim: "{run}: contralateral {contralateral} retractors in phase with each other"
        paper: in phase

  fig10:
    title: "Fig 10: standing legs in a walking animal (Cruse & Saxler)"
    caption: >-
      Some legs walk on treadmills, the others stand on force platforms (30 mV); black:
      retractor motor neurons above 7 mV, last 40 s of 60 s. A: front and middle legs walk,
      hind legs stand; B: left legs walk, right legs stand; C: front legs stand, middle and
      hind legs walk. The paper: in A the standing hind legs push in phase with the retraction
      of the ipsilateral middle leg; in B the standing right front and middle legs show two
      maxima per step cycle; in C the two standing front legs are strongly coupled in phase.
    family: standing_legs
    window_last: 40
    show_last: 40
    runs:
      - {name: saxler_a, experiment: saxler_a, body: hector, velocity: 30, duration: 60,
         label: "A  front and middle legs walk, hind legs stand"}
      - {name: saxler_b, experiment: saxler_b, body: hector, velocity: 30, duration: 60,
         label: "B  left legs walk, right legs stand"}
      - {name: saxler_c, experiment: saxler_c, body: hector, velocity: 30, duration: 60,
         label: "C  front legs stand, middle and hind legs walk"}
    claims:
      channel: retractor
      threshold: 7
      phase_tolerance: 0.15
      min_concentration: 0.8      # in phase: phase concentration at least this
      # A: standing leg in phase with the stance onsets of its walking neighbour
      with_stance: {saxler_a: [[HL, ML], [HR, MR]]}
      # B: standing legs with two bursts per step cycle of the walking reference leg
      bimodal: {saxler_b: {reference: FL, legs: [FR, MR]}}
      bursts_per_cycle: 2
      bursts_tolerance: 0.5
      # C: standing legs bursting in phase with each other
      together: {saxler_c: [[FR, FL]]}
      # bursts of a standing leg closer than this (s) are one maximum (threshold chatter)
      merge_gap: 0.2
    wording:
      with_stance:
        claim: "{run}: standing {items}"
        item: "{leg} in phase with the stance of {reference}"
        paper: in phase
      bimodal:
        claim: "{run}: standing {legs} burst twice per step of {reference} (two maxima)"
      together:
        claim: "{run}: standing {items} burst strongly in phase"
        item: "{leg} and {other}"
        paper: in phase

  s2:
    title: "S2 Fig: five more forward velocities"
    caption: >-
      Footfall patterns of forward walking at 45, 37.5, 35, 32.5 and 12.5 mV (last 80 s of
      80-s runs). The paper calls the patterns near 37.5-35 mV and near 12.5 mV intermediate
      (or tetrapod, depending on the definition); each is a stable pattern.
    family: walking
    window_last: 40
    show_last: 80
    runs:
      - {name: v45, velocity: 45, duration: 80, label: "A  45 mV"}
      - {name: v37.5, velocity: 37.5, duration: 80, label: "B  37.5 mV"}
      - {name: v35, velocity: 35, duration: 80, label: "C  35 mV"}
      - {name: v32.5, velocity: 32.5, duration: 80, label: "D  32.5 mV"}
      - {name: v12.5, velocity: 12.5, duration: 80, label: "E  12.5 mV"}
    claims:
      stable: [v45, v37.5, v35, v32.5, v12.5]
      max_period_cv: 0.1
      speed_order: [v12.5, v32.5, v35, v37.5, v45]

  s3:
    title: "S3 Fig: the transients at 10 and 8 mV"
    caption: >-
      Footfall patterns of the first 240 s at 10 mV (F) and 8 mV (G) from the usual start
      posture. The paper: a stable pentapod pattern emerges at both; at 8 mV only after more
      than 240 s.
    family: walking
    window_last: 80
    show_last: 240
    runs:
      - {name: v10, velocity: 10, duration: 240, label: "F  10 mV"}
      - {name: v8, velocity: 8, duration: 240, label: "G  8 mV"}
    claims:
      gait: {v10: pentapod, v8: pentapod}
      settle: {v8: 240}

  s4:
    title: "S4 Fig: Borgmann's experiment at 40 and 20 mV"
    caption: >-
      As Fig 9, with the walking left front leg at 40 mV (A) and 20 mV (B). The paper: the same
      coupling as at 30 mV; the right hind leg is the least strongly coupled to the walking leg.
    family: one_leg_walking
    window_last: 40
    show_last: 40
    runs:
      - {name: v40, experiment: borgmann, body: hector, velocity: 40, duration: 60, label: "A  40 mV"}
      - {name: v20, experiment: borgmann, body: hector, velocity: 20, duration: 60, label: "B  20 mV"}
    claims:
      channel: retractor
      threshold: 0
      walking_leg: FL
      ipsilateral: [ML, HL]
      contralateral: [FR, MR, HR]
      phase_tolerance: 0.15
      period_tolerance: 0.1
      min_concentration: 0.8      # contralateral legs in phase: phase concentration at least this
      weakest: HR
      weakest_margin: 0.01        # its phase concentration is lower than every other leg's by more
    wording:
      ipsilateral:
        claim: "{run}: {ipsilateral} retractors in phase with {walking_leg} stance, at its period"
        paper: in phase, same period
      contralateral:
        claim: "{run}: contralateral {contralateral} retractors in phase with each other"
        paper: in phase
      weakest:
        claim: "{run}: {weakest} is the leg least coupled to {walking_leg}"
        tolerance: "phase concentration lower than every other leg's by > {weakest_margin}"
        note: "as weakly coupled: {tied}"
