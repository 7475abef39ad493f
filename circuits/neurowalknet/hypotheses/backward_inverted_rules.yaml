nwn: 1
overlay: backward_inverted_rules
description: >
  The paper's Discussion: Drosophila and Aretaon walk backward with the ipsilateral swing
  sequence front-middle-hind, which "would at least require introduction of additional,
  inverted versions of rules 1 and 2i" acting from each leg on its posterior neighbour.
  This overlay adds them over the ipsilateral relation with the roles swapped (from anterior
  to posterior), onto the receivers of the original rules.  Rules 1a and 1b reuse the original
  senders (rule1a.out, rule1b.out).  Rule 2i gets its own sender, a copy of the late-stance
  pulse (rule1b.late -> rule2i.hpf1 -> rule2i.out) with its own threshold: the original
  threshold is 0.004 x bias (0.2 mV) plus a velocity term (0.6 mV at 30 mV, 0 at 50 mV); the
  inverted one is 0 by default (R2i_inv_bias, R2i_inv_vel), so its pulse fires at touch-down,
  before the original pulse to the anterior neighbour.  With one
  shared pulse the front and hind legs of a side swing together (docs/experiments.md,
  "Hypotheses: start configurations and inverted backward rules", which also has the search
  behind these values).  All inverted gains are multiplied by the backward switch, so they act
  only in backward mode; the original rules stay as they are.  Apply after
  experiments/backward.yaml.
add_params:
  R1a_inv: {value: 0, doc: gain of inverted rule 1a (anterior swing -> posterior keeps stance)}
  R1b_inv: {value: 0, doc: gain of inverted rule 1b (anterior early stance -> posterior keeps stance)}
  R2i_inv: {value: 3, doc: gain of inverted rule 2i (anterior stance pulse -> posterior starts swing)}
  R2i_inv_bias: {value: 0, doc: "weight of the bias on the inverted 2i threshold (original rule 1b/2i: 0.004)"}
  R2i_inv_vel: {value: 0, doc: "weight of the velocity threshold on the inverted 2i threshold (original: 1)"}
modules:
  leg:
    units:
      add:
        - {name: rule2i_inv.late, group: rule2i_inv, label: inverted 2i late stance, colour: brown}
        - name: rule2i_inv.hpf1
          kind: bandpass
          bandpass: {rise: 1e-3, fall: 0.1}
          group: rule2i_inv
          label: inverted 2i HPF 1
          colour: brown
        - name: rule2i_inv.out
          kind: bandpass
          cm: 5
          bandpass: {rise: 1e-3, fall: 0.1}
          group: rule2i_inv
          label: inverted 2i out
          colour: brown
    synapses:
      add:
        rule1b.timer -> rule2i_inv.late: 1
        bias.inh -| rule2i_inv.late: R2i_inv_bias
        rule2i.vel_thr -| rule2i_inv.late: R2i_inv_vel
        rule2i_inv.late -> rule2i_inv.hpf1: 90
        rule2i_inv.hpf1 -> rule2i_inv.out: 90
    ports:
      add: [rule2i_inv.out]
couplings:
  add:
    - {name: rule1a_inv, relation: ipsilateral, from: anterior, to: posterior, source: rule1a.out, target: coord.stance_in, gain: R1a_inv * backward, reset: true}
    - {name: rule1b_inv, relation: ipsilateral, from: anterior, to: posterior, source: rule1b.out, target: coord.stance_in, gain: R1b_inv * backward, reset: true}
    - {name: rule2i_inv, relation: ipsilateral, from: anterior, to: posterior, source: rule2i_inv.out, target: coord.swing_in, gain: R2i_inv * backward, reset: true}
run:
  velocity: 30        # front-middle-hind at 20-40 mV; at 50 mV the order degenerates (docs/experiments.md)
  duration: 50
