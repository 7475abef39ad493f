nwn: 1
circuit: hexapod
description: >
  Interleg coordination: after every step each rule adds a scaled copy of a sender unit's
  state onto a receiver unit of a neighbouring leg (not a synapse: no clip, no membrane).
# Expansion order = summation order of every receiver: relations in order, pairs in order,
# couplings in the order below, both directions first role first.  That reproduces the
# reference order for every receiver, e.g. ML.141 = 0 + FL.149 (3i) + HL.160 (2i) + MR.157 (2c).

relations:
  ipsilateral: {roles: [anterior, posterior], pairs: [[FL, ML], [ML, HL], [FR, MR], [MR, HR]]}
  contralateral: {roles: [left, right], pairs: [[FL, FR], [ML, MR], [HL, HR]]}

couplings:
  # ---------------- ipsilateral ----------------
  - {name: rule1a, relation: ipsilateral, from: posterior, to: anterior, source: rule1a.out, target: coord.stance_in, gain: R1a, reset: true}
  - {name: rule1b, relation: ipsilateral, from: posterior, to: anterior, source: rule1b.out, target: coord.stance_in, gain: R1b, reset: true}
  - {name: rule2i, relation: ipsilateral, from: posterior, to: anterior, source: rule2i.out, target: coord.swing_in, gain: R2i, reset: true}
  - {name: rule3i, relation: ipsilateral, from: anterior, to: posterior, source: rule3i.out, target: coord.swing_in, gain: R3i, reset: true}
  - {name: rule5i, relation: ipsilateral, both: true, source: rule5.alpha.out, target: rule5.alpha.ipsi_in, gain: R5i}
  - {name: rule5iD, relation: ipsilateral, both: true, source: rule5.beta.out, target: rule5.beta.ipsi_in, gain: R5iD}
  - {name: rule5Pi, relation: ipsilateral, both: true, source: rule5p.out, target: rule5p.ipsi_in, gain: R5Pi}
  # ---------------- contralateral ----------------
  - {name: rule2c, relation: contralateral, both: true, source: rule2c.out, target: coord.swing_in, gain: {FL-FR: R2cf, ML-MR: R2cm, HL-HR: R2ch}, reset: true}
  # the reference has no rule-3c line between the middle legs
  - {name: rule3c, relation: contralateral, both: true, source: rule3c.out, target: coord.swing_in, gain: {FL-FR: R3cf, HL-HR: R3ch}, reset: true}
  - {name: rule5c, relation: contralateral, both: true, source: rule5.alpha.out, target: rule5.alpha.contra_in, gain: {FL-FR: R5c, ML-MR: R5c}}
  - {name: rule5cD, relation: contralateral, both: true, source: rule5.beta.out, target: rule5.beta.contra_in, gain: {FL-FR: R5cD, ML-MR: R5cD}}
  # hind legs: rule 5 enters the anti-phase path (175/305) instead
  - {name: rule5ch, relation: contralateral, both: true, source: rule5.alpha.out, target: rule5.alpha.hind_in, gain: {HL-HR: R5ch}}
  - {name: rule5chD, relation: contralateral, both: true, source: rule5.beta.out, target: rule5.beta.hind_in, gain: {HL-HR: R5chD}}
  - {name: rule5Pc, relation: contralateral, both: true, source: rule5p.out, target: rule5p.contra_in, gain: R5Pc}
