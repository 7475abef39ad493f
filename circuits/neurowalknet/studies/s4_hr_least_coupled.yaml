# nwn search circuits/neurowalknet/studies/s4_hr_least_coupled.yaml --out DIR
#
# S4 Fig: "the right hind leg is less strongly coupled than all other legs" to the walking left
# front leg in Borgmann's preparation, at 40 and 20 mV. In the reference the three right legs
# burst in lockstep, so HR is exactly as weakly coupled as FR and MR (docs/experiments.md, S4).
# The search varies the rule-5 gains that couple the deafferented legs (ipsilateral, and
# contralateral in and anti-phase, front/middle and hind) and asks for HR's phase concentration
# to FL's stance to be the lowest by a margin, while the Fig 9 claims (the ipsilateral legs in
# phase with FL's stance, the contralateral legs in phase with each other) keep holding.
nwn_study: 1
study: s4_hr_least_coupled
description: >-
  Rule-5 gains under which HR is the leg least coupled to the walking FL in Borgmann's
  preparation at 40 and 20 mV (S4 Fig), the other Borgmann claims kept.
circuit: ../hexapod.yaml
runs:
  s4: {figure: s4}
parameters:
  R5i: {low: 0, high: 0.4}
  R5iD: {low: 0, high: 0.4}
  R5c: {low: 0, high: 0.3}
  R5cD: {low: 0, high: 0.3}
  R5ch: {low: 0, high: 0.3}
  R5chD: {low: 0, high: 0.3}
metrics:
  hr40: {run: s4, path: v40.lock_to_stance.HR.concentration}
  fr40: {run: s4, path: v40.lock_to_stance.FR.concentration}
  mr40: {run: s4, path: v40.lock_to_stance.MR.concentration}
  hr20: {run: s4, path: v20.lock_to_stance.HR.concentration}
  fr20: {run: s4, path: v20.lock_to_stance.FR.concentration}
  mr20: {run: s4, path: v20.lock_to_stance.MR.concentration}
search:
  trials: 32
  batch: 4
  seed: 0
  objective:
    - {metric: hr40, below: [fr40, mr40], margin: 0.05}
    - {metric: hr20, below: [fr20, mr20], margin: 0.05}
    - {claim: "HR is the leg least coupled to FL", run: s4, weight: 1}
    - {claim: "retractors in phase with FL stance", run: s4, weight: 1}
