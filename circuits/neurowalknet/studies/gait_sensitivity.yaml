# nwn sensitivity circuits/neurowalknet/studies/gait_sensitivity.yaml --out DIR
#
# Which of the coordination-rule gains (rules 1-3) and the anterior/posterior extreme positions
# (AEP/PEP, all six legs together) govern the step period and the contralateral phase of the
# forward walk, at 30 mV (tetrapod) and 15 mV (slow tetrapod). Morris screening: 3 trajectories of
# 12 points on a 4-level grid, each point walked at both velocities (72 walks of 50 s on Hector,
# analysed from 15 s). Gains range from half to one and a half times the reference value.
nwn_study: 1
study: gait_sensitivity
description: >-
  Morris screening of the rule 1-3 gains and the AEP/PEP set points (all legs) on the FL step
  period, the front and hind contralateral phases and the tetrapod share of forward walking at
  30 and 15 mV, from the paper's start posture.
circuit: ../hexapod.yaml
runs:
  walk: {velocity: [30, 15], duration: 50, t_start: 15}
parameters:
  R1a: {low: 0.5, high: 1.5}
  R1b: {low: 0.5, high: 1.5}
  R2i: {low: 1.5, high: 4.5}
  R2cf: {low: 0.5, high: 1.5}
  R2cm: {low: 0.5, high: 1.5}
  R2ch: {low: 1.5, high: 4.5}
  R3i: {low: 0.5, high: 1.5}
  R3cf: {low: 0.5, high: 1.5}
  R3ch: {low: 1.5, high: 4.5}
  aep[FL,FR,ML,MR,HL,HR]: {low: 36, high: 44}
  pep[FL,FR,ML,MR,HL,HR]: {low: 3, high: 9}
metrics:
  period: {run: walk, path: gait.legs.FL.period_mean}
  contra_front: {run: walk, path: gait.contralateral_phase.FR/FL, circular: true}
  contra_hind: {run: walk, path: gait.contralateral_phase.HR/HL, circular: true}
  tetrapod: {run: walk, path: gait.gait_class, equals: tetrapod}
sensitivity: {method: morris, trajectories: 3, levels: 4, seed: 0}
