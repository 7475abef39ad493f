# nwn search circuits/neurowalknet/studies/fig8d_search.yaml --out DIR
#
# The Fig 8D search of docs/experiments.md ("Fig 8 in depth", tables 4.1-4.6, done by hand),
# as one study: the rule-5 gains over their ranges, the four Knebel preparations of Fig 8 with
# the symmetry-breaking start (hypotheses/knebel_symmetry_break.yaml) as in the hand search,
# 150 s each, analysed over the last 75 s (figures.yaml). The objective asks for the Fig 8D
# pattern in KnMet (contralateral legs in anti-phase, ipsilateral in phase) AND for Fig 8A-C to
# stay in phase: the question the hand search left open ("no documented change keeps both").
# Both claims require every leg phase-locked to FL (figures.yaml: lock_concentration,
# lock_period_spread): two sides that drift pass through anti-phase on the way, and the first
# run of this search found exactly that (docs/experiments.md). The lock terms below guide the
# search towards locked patterns.
nwn_study: 1
study: fig8d_search
description: >-
  Rule-5 gains (R5chD, R5iD, R5cD, R5c, R5ch) that give the Fig 8D pattern in KnMet
  (contralateral anti-phase, ipsilateral in phase) while KnAll, KnPro and KnMes keep all six
  hemiganglia in phase; the four Fig 8 runs with the symmetry-breaking start.
circuit: ../hexapod.yaml
runs:
  fig8: {figure: fig8, overlays: [../hypotheses/knebel_symmetry_break.yaml]}
parameters:
  R5chD: {low: 0, high: 1}
  R5iD: {low: 0.1, high: 0.4}
  R5cD: {low: 0, high: 0.3}
  R5c: {low: 0, high: 0.3}
  R5ch: {low: 0, high: 0.3}
metrics:
  meta_contra_front: {run: fig8, path: knebel_meta.contralateral_phase.FR/FL, circular: true}
  meta_contra_middle: {run: fig8, path: knebel_meta.contralateral_phase.MR/ML, circular: true}
  meta_contra_hind: {run: fig8, path: knebel_meta.contralateral_phase.HR/HL, circular: true}
  meta_ML: {run: fig8, path: knebel_meta.phase.ML, circular: true}
  meta_HL: {run: fig8, path: knebel_meta.phase.HL, circular: true}
  meta_lock_FR: {run: fig8, path: knebel_meta.phase_concentration.FR}
  meta_lock_HR: {run: fig8, path: knebel_meta.phase_concentration.HR}
  meta_spread: {run: fig8, path: knebel_meta.period_spread}
search:
  trials: 48
  batch: 8
  seed: 0
  objective:
    - {metric: meta_contra_front, target: 0.5}
    - {metric: meta_contra_middle, target: 0.5}
    - {metric: meta_contra_hind, target: 0.5}
    - {metric: meta_ML, target: 0}
    - {metric: meta_HL, target: 0}
    - {metric: meta_lock_FR, at_least: 0.9}
    - {metric: meta_lock_HR, at_least: 0.9}
    - {metric: meta_spread, at_most: 0.001, weight: 10}
    - {claim: "knebel_meta: ipsilateral legs in phase, contralateral legs in anti-phase", run: fig8}
    - {claim: "all six hemiganglia burst in phase", run: fig8, weight: 2}
