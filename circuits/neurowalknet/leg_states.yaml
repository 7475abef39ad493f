nwn: 1
module: leg
# Behavioural states of one leg (Fig 2, grey "motivation" units): the leg-on / bias loop,
# the swing/stance and forward/backward winner-take-all pairs with their copies, the
# swing-lift band-pass, and the threshold switches that move the leg
# between swing and stance (AEP, PEP, load).  Also the pilocarpine (deafferentation)
# interventions.  Included LAST of the leg parts by leg.yaml, so that its pre and post
# conditions follow the reference order (P4/P5 before P9; Q1..Q4 after M4).

params:
  aep_load: where(curve, curve_aepload, aepload)    # alpha position of a load-triggered AEP

aliases:
  swing: state.swing > state.stance
  stance: state.stance > state.swing
  fw_gate: fb.forward > fb.backward
  bw_gate: fb.forward < fb.backward

units:
  # ---- bias and leg-on loop (both start at 110 and settle at 50) ----
  - {name: bias, init: 110, sign: excitatory, ref: 120, group: bias, label: bias, colour: white}
  - {name: bias.inh, twin_of: bias, sign: inhibitory, ref: 120, group: bias, label: bias (inh), colour: white}
  - {name: leg_on, init: 110, ref: 121, group: motivation, label: leg, colour: grey}
  # ---- swing / stance WTA ----
  - {name: state.swing, cm: 5, sign: excitatory, ref: 122, group: motivation, label: SW, colour: grey}
  - {name: state.swing.inh, twin_of: state.swing, sign: inhibitory, ref: 122, group: motivation, label: SW (inh), colour: grey}
  - {name: state.stance, cm: 5, init: 110, sign: excitatory, ref: 123, group: motivation, label: ST, colour: grey}
  - {name: state.stance.inh, twin_of: state.stance, sign: inhibitory, ref: 123, group: motivation, label: ST (inh), colour: grey}
  # ---- forward / backward WTA (mode set by the initial state only) ----
  - {name: fb.forward, cm: 3.5, init: 110, ref: 124, group: motivation, label: fw, colour: grey}
  - {name: fb.backward, cm: 3.5, init: 0, ref: 125, group: motivation, label: bw, colour: grey}
  # ---- state copies ----
  - {name: state.swing_copy, ref: 126, group: motivation, label: SW copy, colour: grey}
  - {name: state.stance_copy, init: 110, ref: 127, group: motivation, label: ST copy, colour: grey}
  - {name: fb.backward_copy, init: 0, ref: 132, group: motivation, label: bw copy, colour: grey}
  - {name: fb.forward_copy, init: 110, ref: 133, group: motivation, label: fw copy, colour: grey}
  - {name: state.stance_gate, ref: 134, group: motivation, label: ST gate, colour: blue}
  - {name: state.swing_gate, init: 110, ref: 135, group: motivation, label: SW gate, colour: green}
  # ---- swing lift: band-pass pulse at swing onset ----
  - name: lift.pulse
    kind: bandpass
    cm: 5
    bandpass: {rise: swing_tau, fall: 0.1}
    ref: 138
    group: swing_lift
    label: swing lift
    colour: green
  - {name: lift.relay, ref: 139, group: swing_lift, label: lift relay, colour: green}
  # ---- triggers: coordination inputs plus the threshold switches ----
  - {name: trigger.swing_relay, ref: 142, group: swing_stance, label: swing relay, colour: turquoise}
  - {name: trigger.stance, ref: 170, group: swing_stance, label: load on, colour: turquoise}
  - {name: trigger.swing, ref: 171, group: swing_stance, label: load off, colour: turquoise}

synapses:
  leg_on -> bias: 1
  state.swing -> leg_on: 1
  state.stance -> leg_on: 1
  fb.forward -> leg_on: 1
  fb.backward -> leg_on: 1
  leg_on -> state.swing: 1
  trigger.swing -> state.swing: 1
  state.stance_copy -| state.swing: 10
  leg_on -> state.stance: 1
  trigger.stance -> state.stance: 1
  state.swing_copy -| state.stance: 10
  trigger.swing_relay -| state.stance: 1
  leg_on -> fb.forward: 1
  fb.backward_copy -| fb.forward: 10
  leg_on -> fb.backward: 1
  fb.forward_copy -| fb.backward: 10
  state.swing -> state.swing_copy: 1
  state.stance -> state.stance_copy: 1
  fb.backward -> fb.backward_copy: 1
  fb.forward -> fb.forward_copy: 1
  state.stance -> state.stance_gate: 20
  state.swing -> state.swing_gate: 1
  state.swing -> lift.pulse: 1
  lift.pulse -> lift.relay: 1
  trigger.swing -> trigger.swing_relay: 1
  coord.stance_in -> trigger.stance: 1
  coord.swing_in -> trigger.swing: 1

conditions:
  # ---------------- pre ----------------
  # pilocarpine (P9): tonic drive of all half-centres while in stance, from the 10th step
  - name: pilo_drive
    phase: pre
    when: pilo and step >= 10 and stance
    iapp: {alpha.pro.pmn: 40, alpha.ret.pmn: 25, beta.lev.sum: 40, beta.dep.sum: 25, gamma.flex.pmn: 50, gamma.ext.pmn: 50}
    set: {state.stance: 50}
  # ---------------- before the clip ----------------
  # pilocarpine (O2): alpha sensory input sums cut; symmetry-breaking kick at step 10
  - name: pilo_deafferent
    phase: before_clip
    when: pilo
    set: {alpha.pro.sum: 0, alpha.ret.sum: 0}
  - name: pilo_kick
    phase: before_clip
    when: pilo and step == 10
    set: {alpha.pro.pmn: alpha.pro.pmn + 2, gamma.flex.pmn: gamma.flex.pmn + 2}
  # ---------------- post (act on the next step) ----------------
  - name: clear_triggers                       # Q1
    phase: post
    iapp: {state.stance: 0, trigger.stance: 0, trigger.swing: 0}
  # forward block (Q2), gated by the forward/backward state
  - name: aep                                  # position AEP -> stance
    phase: post
    when: fw_gate and iapp(alpha.sensor) > aep
    set: {state.stance: 50}
  - name: pro_release                          # protractor bias reset
    phase: post
    when: fw_gate
    iapp: {alpha.pro.pmn: 0}
  - name: load_aep                             # ground contact during swing -> stance
    phase: post
    when: fw_gate and swing and loadbeta < loadthr and beta.dep.mn > 0.1 and alpha.sensor > aep_load
    set: {state.stance: 50}
    iapp: {alpha.pro.pmn: -5}
  - name: pep                                  # PEP -> swing (curve walking: also a gamma limit)
    phase: post
    when: fw_gate and stance and (iapp(alpha.sensor) < pep or (curve and curve_gamma_pep and gamma.sensor > 40))
    iapp: {trigger.swing: 50}
  - name: stance_load                          # load signal holding stance
    phase: post
    when: fw_gate and stance
    iapp: {trigger.stance: "where(iapp(alpha.sensor) < pep + 10, 0.5 * iapp(alpha.sensor), 10)"}
  - name: swing_under_load                     # obstacle during swing: stop protraction
    phase: post
    when: fw_gate and swing and loadbeta < loadthr
    iapp: {alpha.pro.pmn: "where(beta.lev.mn > 0.1, -50, 0)"}
  # backward block (Q4)
  - name: aep_backward                         # front extreme -> swing
    phase: post
    when: bw_gate and iapp(alpha.sensor) > aep
    iapp: {trigger.swing: 50}
  - name: pep_backward                         # rear extreme -> stance
    phase: post
    when: bw_gate and iapp(alpha.sensor) < pep
    iapp: {state.stance: 50}
