nwn: 1
module: leg
# Coordination rules inside one leg (Fig 2, brown, ochre and light-yellow units):
# the sender units whose states are injected into neighbouring legs (interleg.yaml) and
# the receiver units that collect those injections.
#   rule 1a  swing of this leg      -> anterior leg: prolong stance      (158 -> 140)
#   rule 1b  late stance            -> anterior leg: prolong stance      (146 -> 140)
#   rule 2i  touch-down (stance onset, band-pass) -> anterior leg: start swing  (160 -> 141)
#   rule 3i  position past a threshold -> posterior leg: start swing     (149 -> 141)
#   rule 2c, 3c  the same towards the contralateral leg                  (157, 152 -> 141)
#   rule 5   load/co-activation of the alpha and beta PMNs (172, 302 -> 173..175, 303..305)
#   rule 5P  ("Pearson") levator co-activation, Run only                 (301 -> 310, 311)

ports:
  - rule1a.out
  - rule1b.out
  - rule2i.out
  - rule3i.out
  - rule2c.out
  - rule3c.out
  - rule5.alpha.out
  - rule5.beta.out
  - rule5p.out
  - coord.stance_in
  - coord.swing_in
  - rule5.alpha.ipsi_in
  - rule5.alpha.contra_in
  - rule5.alpha.hind_in
  - rule5.beta.ipsi_in
  - rule5.beta.contra_in
  - rule5.beta.hind_in
  - rule5p.ipsi_in
  - rule5p.contra_in

units:
  # ---- receivers of rules 1 (stance side) and 2/3 (swing side); reset before each injection ----
  - {name: coord.stance_in, ref: 140, group: coordination, label: rules 1a/1b in, colour: brown}
  - {name: coord.swing_in, ref: 141, group: coordination, label: rules 2/3 in, colour: brown}
  # ---- rule 1a: swing trace ----
  - {name: rule1a.trace, cm: 10, ref: 155, group: rule1a, label: swing trace, colour: brown}
  - {name: rule1a.slow, cm: 80, ref: 154, group: rule1a, label: slow trace, colour: brown}
  - {name: rule1a.out, ref: 158, group: rule1a, label: 1a out, colour: brown}
  # ---- rules 1b / 2i: stance-duration integrator ----
  - {name: rule1b.timer, ref: 143, group: rule1b, label: stance timer, colour: brown}
  - {name: rule1b.late, ref: 144, group: rule1b, label: late stance, colour: brown}
  - {name: rule1b.stop, ref: 153, group: rule1b, label: 1b stop, colour: brown}
  - {name: rule1b.out, ref: 146, group: rule1b, label: 1b out, colour: brown}
  - name: rule2i.hpf1
    kind: bandpass
    bandpass: {rise: 1e-3, fall: 0.1}
    ref: 145
    group: rule2i
    label: 2i HPF 1
    colour: brown
  - name: rule2i.out
    kind: bandpass
    cm: 5
    bandpass: {rise: 1e-3, fall: 0.1}
    ref: 160
    group: rule2i
    label: 2i out (HPF 2)
    colour: brown
  - {name: rule2i.vel_inv, iapp: (50 - vel.in) * (50 / 30) * 0.85, ref: 161, group: rule2i, label: 50 - vel, colour: brown}
  - {name: rule2i.vel_thr, ref: 162, group: rule2i, label: velocity threshold, colour: brown}
  # ---- rule 3i: position thresholds (on / off) ----
  - {name: rule3i.vel_inv, iapp: 50, ref: 137, group: rule3i, label: 50 - vel, colour: brown}
  - {name: rule3i.on, iapp: pep, ref: 164, group: rule3i, label: 3i thr on, colour: brown}
  - {name: rule3i.off, iapp: pep - 3, ref: 147, group: rule3i, label: 3i thr off, colour: brown}
  - {name: rule3i.relay, ref: 148, group: rule3i, label: 3i relay, colour: brown}
  - name: rule3i.out
    kind: bandpass
    bandpass: {rise: 1e-4, fall: 0.1}
    ref: 149
    group: rule3i
    label: 3i out
    colour: brown
  # ---- rule 3c (slow walking only: gated off above ~12 mV) ----
  - {name: rule3c.on, iapp: 0.57 * ampl + pep, ref: 150, group: rule3c, label: 3c thr on, colour: brown}
  - {name: rule3c.off, iapp: 0.57 * ampl + pep - 3, ref: 165, group: rule3c, label: 3c thr off, colour: brown}
  - {name: rule3c.mid, ref: 151, group: rule3c, label: 3c on - off, colour: brown}
  - {name: rule3c.out, max: 25, ref: 152, group: rule3c, label: 3c out, colour: brown}
  - {name: rule3c.vel_gate, iapp: vel.in - 12, ref: 168, group: rule3c, label: vel - 12, colour: brown}
  # ---- rule 2c ----
  - {name: rule2c.thr_fw, iapp: 0.87 * ampl + pep, ref: 156, group: rule2c, label: 2c thr fw, colour: brown}
  - {name: rule2c.thr_bw, iapp: -(0.4 * ampl + pep), ref: 159, group: rule2c, label: 2c thr bw, colour: brown}
  - name: rule2c.hpf
    kind: bandpass
    bandpass: {rise: 5e-3, fall: 0.1}
    ref: 166
    group: rule2c
    label: 2c HPF
    colour: brown
  - {name: rule2c.mid, ref: 167, group: rule2c, label: 2c minus bias, colour: brown}
  - {name: rule2c.out, max: 30, ref: 157, group: rule2c, label: 2c out, colour: brown}
  # ---- rule 5, alpha (retractor load) ----
  - {name: rule5.alpha.out, iapp: -20, ref: 172, group: rule5_alpha, label: 5 out, colour: ochre}
  - {name: rule5.alpha.ipsi_in, ref: 173, group: rule5_alpha, label: 5i in, colour: ochre}
  - {name: rule5.alpha.contra_in, ref: 174, group: rule5_alpha, label: 5c in, colour: ochre}
  - {name: rule5.alpha.hind_in, ref: 175, group: rule5_alpha, label: 5ch in, colour: ochre}
  - {name: rule5.alpha.antiphase_inh, ref: 176, group: rule5_alpha, label: 5ch inh Ret, colour: ochre}
  - {name: rule5.alpha.inphase_inh, ref: 177, group: rule5_alpha, label: 5i/5c inh Pro, colour: ochre}
  - {name: rule5.alpha.antiphase, ref: 178, group: rule5_alpha, label: 5ch path, colour: ochre}
  - {name: rule5.alpha.inphase, ref: 179, group: rule5_alpha, label: 5i/5c path, colour: ochre}
  # ---- rule 5, beta (depressor load) ----
  - {name: rule5.beta.out, iapp: -20, ref: 302, group: rule5_beta, label: 5D out, colour: ochre}
  - {name: rule5.beta.ipsi_in, ref: 303, group: rule5_beta, label: 5iD in, colour: ochre}
  - {name: rule5.beta.contra_in, ref: 304, group: rule5_beta, label: 5cD in, colour: ochre}
  - {name: rule5.beta.hind_in, ref: 305, group: rule5_beta, label: 5chD in, colour: ochre}
  - {name: rule5.beta.antiphase_inh, ref: 306, group: rule5_beta, label: 5chD inh Dep, colour: ochre}
  - {name: rule5.beta.inphase_inh, ref: 307, group: rule5_beta, label: 5iD/5cD inh Lev, colour: ochre}
  - {name: rule5.beta.antiphase, ref: 308, group: rule5_beta, label: 5chD path, colour: ochre}
  - {name: rule5.beta.inphase, ref: 309, group: rule5_beta, label: 5iD/5cD path, colour: ochre}
  # ---- rule 5P (Run only) ----
  - {name: rule5p.out, ref: 301, group: rule5p, label: 5P out, colour: light_yellow}
  - {name: rule5p.ipsi_in, ref: 310, group: rule5p, label: 5Pi in, colour: light_yellow}
  - {name: rule5p.contra_in, ref: 311, group: rule5p, label: 5Pc in, colour: light_yellow}
  - {name: rule5p.sum, ref: 312, group: rule5p, label: 5P sum, colour: light_yellow}
  - {name: rule5p.fast_inh, ref: 318, group: rule5p, label: 5P fast inh, colour: light_yellow}
  - {name: rule5p.slow, cm: 100, ref: 319, group: rule5p, label: 5P slow (LPF), colour: light_yellow}
  - {name: rule5p.slow_inh, ref: 320, group: rule5p, label: 5P slow inh, colour: light_yellow}
  - {name: rule5p.gate, ref: 322, group: rule5p, label: 5P gate, colour: light_yellow}

synapses:
  # ---- receivers ----
  srp.run -| coord.stance_in: 10
  srp.run -| coord.swing_in: 10
  # ---- rule 1a ----
  state.swing -> rule1a.trace: 1
  rule1a.trace -> rule1a.slow: 1
  rule1a.slow -> rule1a.out: 1
  rule1a.trace -> rule1a.out: 1
  # ---- rules 1b / 2i ----
  leg_on -> rule1b.timer: 1e-4
  rule1b.timer -> rule1b.timer: 0.9999
  state.swing_copy -| rule1b.timer: 10
  rule1b.timer -> rule1b.late: 1
  bias.inh -| rule1b.late: 0.004
  rule2i.vel_thr -| rule1b.late: 1
  rule1b.late -> rule1b.stop: 40
  rule1b.timer -> rule1b.out: 40
  rule1b.stop -| rule1b.out: 5
  rule1b.late -> rule2i.hpf1: 90
  rule2i.hpf1 -> rule2i.out: 90
  rule2i.vel_inv -> rule2i.vel_thr: 0.75 * 0.04 * 3 / (5 * 0.85)
  # ---- rule 3i ----
  vel.box.inh -| rule3i.vel_inv: 1
  state.swing_copy -| rule3i.vel_inv: 1
  vel.in -> rule3i.on: 2.4 / 4.3
  alpha.sensor -| rule3i.on: 1
  state.swing_copy -| rule3i.on: 5
  rule3i.vel_inv -| rule3i.on: 0.25
  vel.in -> rule3i.off: 0.4 / 4.3
  alpha.sensor -| rule3i.off: 1
  state.swing_copy -| rule3i.off: 5
  rule3i.on -> rule3i.relay: 10
  rule3i.relay -> rule3i.out: 2
  rule3i.off -| rule3i.out: 25
  # ---- rule 3c ----
  alpha.sensor -| rule3c.on: 1
  state.swing_copy -| rule3c.on: 5
  alpha.sensor -| rule3c.off: 1
  state.swing_copy -| rule3c.off: 5
  rule3c.on -> rule3c.mid: 5
  rule3c.off -| rule3c.mid: 50
  rule3c.mid -> rule3c.out: 5
  rule3c.vel_gate -| rule3c.out: 80
  # ---- rule 2c ----
  alpha.sensor -| rule2c.thr_fw: 1
  fb.backward_copy -| rule2c.thr_fw: 10
  alpha.sensor.exc -> rule2c.thr_bw: 1
  fb.forward_copy -| rule2c.thr_bw: 10
  rule2c.thr_fw -> rule2c.hpf: 90
  rule2c.thr_bw -> rule2c.hpf: 90
  rule2c.hpf -> rule2c.mid: 1
  bias.inh -| rule2c.mid: 0.18
  rule2c.mid -> rule2c.out: 10
  # ---- rule 5 alpha ----
  alpha.ret.pmn -> rule5.alpha.out: where(standL, 2, 1)
  srp.run -| rule5.alpha.out: 10
  rule5.alpha.ipsi_in -> rule5.alpha.inphase: 1
  rule5.alpha.contra_in -> rule5.alpha.inphase: where(deaff_only, 0, 1)
  state.swing_copy -| rule5.alpha.inphase: where(pilo, 0, 30)
  rule5.alpha.inphase -> rule5.alpha.inphase_inh: 1
  rule5.alpha.inphase -> alpha.ret.pmn: 0.3           # in-phase support of the retractor
  rule5.alpha.inphase_inh -| alpha.pro.pmn: 2
  rule5.alpha.hind_in -> rule5.alpha.antiphase: 1
  state.stance_gate -| rule5.alpha.antiphase: where(pilo, 0, 30)
  rule5.alpha.antiphase -> rule5.alpha.antiphase_inh: 1
  rule5.alpha.antiphase -> alpha.pro.pmn: 1           # anti-phase support of the protractor
  rule5.alpha.antiphase_inh -| alpha.ret.pmn: 0.3
  # ---- rule 5 beta ----
  beta.dep.pmn -> rule5.beta.out: 1
  srp.run -| rule5.beta.out: 10
  rule5.beta.ipsi_in -> rule5.beta.inphase: 1
  rule5.beta.contra_in -> rule5.beta.inphase: where(deaff_only, 0, 1)
  state.swing_copy -| rule5.beta.inphase: where(pilo, 0, 30)
  rule5.beta.inphase -> rule5.beta.inphase_inh: 1
  rule5.beta.inphase -> beta.dep.pmn: 0.3
  rule5.beta.inphase_inh -| beta.lev.pmn: 2
  rule5.beta.hind_in -> rule5.beta.antiphase: 1
  state.stance_gate -| rule5.beta.antiphase: where(pilo, 0, 30)
  rule5.beta.antiphase -> rule5.beta.antiphase_inh: 1
  rule5.beta.antiphase -> beta.lev.pmn: 1
  rule5.beta.antiphase_inh -| beta.dep.pmn: 0.3
  # ---- rule 5P ----
  beta.lev.pmn -> rule5p.out: 1
  rule5p.ipsi_in -> rule5p.sum: 1
  rule5p.contra_in -> rule5p.sum: 1
  rule5p.gate -| rule5p.sum: 10
  rule5p.sum -> rule5p.fast_inh: 1
  rule5p.fast_inh -| beta.lev.pmn: 4
  rule5p.sum -> rule5p.slow: 5
  rule5p.slow -> rule5p.slow_inh: 4
  rule5p.slow_inh -| beta.lev.pmn: 4
  rule5p.sum -> beta.dep.adapt: 0.2
  leg_on -> rule5p.gate: 1
  srp.run -| rule5p.gate: 5

conditions:
  # treadmill leg (P4): the rule-5 output gets a 15x stronger retractor input while the
  # leg is in stance in the rear half of its range (a leg standing on a transducer keeps 2)
  - name: treadmill_rule5
    phase: pre
    when: frictW and not standL and alpha.sensor > 25 and stance
    scale: {alpha.ret.pmn -> rule5.alpha.out: 15}
  # the in-phase rule-5 receivers 173 and 175 are bounded after the injections
  - name: rule5_receiver_clip
    phase: after_injections
    set:
      rule5.alpha.ipsi_in: min(rule5.alpha.ipsi_in, 50)
      rule5.alpha.hind_in: min(rule5.alpha.hind_in, 50)
