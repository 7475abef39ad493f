nwn: 1
module: leg
# The three joint controllers of one leg (Fig 2, red/green/blue branches).
# Every joint has an agonist and an antagonist branch:
#   motor neuron (mn) <- premotor half-centre unit (pmn) <- input sum (sum)
#   sum <- swing error relay (relay) + feed-forward (ff, saturating) + stance input
#   pmn -> band-pass adaptation unit (adapt) -| the other pmn   (half-centre coupling)
# alpha: protractor (pro) / retractor (ret); beta: levator (lev) / depressor (dep);
# gamma: flexor (flex) / extensor (ext).  The sensor units live in body_mapping.yaml,
# the beta set points in height_net.yaml.

params:
  # swing set points of alpha and gamma (forward), changed per leg in curve walking
  alpha_swing_sp: where(curve, curve_alpha_sp, 50)
  gamma_swing_sp: where(curve, curve_gamma_sp, gamma_aep)
  # motor-neuron gains (1 in walking, per leg in Run)
  mn_w_pro: where(run, run_w_pro, 1)
  mn_w_ret: where(run, run_w_ret, 1)
  mn_w_lev: where(run, run_w_lev, 1)
  mn_w_dep: where(run, run_w_dep, 1)
  mn_w_flex: where(run, run_w_flex, 1)
  mn_w_ext: where(run, run_w_ext, 1)

units:
  # ======================= alpha: protractor =======================
  - {name: alpha.pro.mn, ref: 1, group: alpha_pro, label: Pro MN, colour: red}
  - {name: alpha.pro.pmn, ref: 2, group: alpha_pro, label: Pro PMN, colour: red}
  - name: alpha.pro.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 3e-4, 1e-4)", fall: 0.1}
    ref: 3
    group: alpha_pro
    label: Pro adapt
    colour: red
  - {name: alpha.pro.sum, ref: 4, group: alpha_pro, label: Pro input sum, colour: red}
  - {name: alpha.pro.relay, ref: 5, group: alpha_pro, label: Pro error relay, colour: green}
  - {name: alpha.pro.ff, ref: 6, group: alpha_pro, label: Pro feed-forward, colour: green}
  - {name: alpha.pro.error, ref: 7, group: alpha_pro, label: Pro swing error, colour: green}
  - {name: alpha.pro.setpoint, ref: 10, group: alpha_pro, label: Pro set point, colour: green}
  - {name: alpha.pro.stance_in, ref: 11, group: alpha_pro, label: Pro stance input, colour: blue}
  - {name: alpha.pro.sp_fw, iapp: "where(forward, alpha_swing_sp, 0)", ref: 13, group: alpha_pro, label: Pro AEP fw, colour: green}
  - {name: alpha.pro.sp_bw, iapp: 0, ref: 14, group: alpha_pro, label: Pro set point bw, colour: green}
  - {name: alpha.o1.fw, ref: 15, group: alpha_pro, label: O1 fw (dead), colour: blue}
  - {name: alpha.o1.bw, cm: 5, ref: 16, group: alpha_ret, label: O1 bw (dead), colour: blue}
  # ======================= alpha: retractor =======================
  - {name: alpha.ret.mn, ref: 21, group: alpha_ret, label: Ret MN, colour: red}
  - {name: alpha.ret.pmn, ref: 22, group: alpha_ret, label: Ret PMN, colour: red}
  - name: alpha.ret.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 1.4e-4, 1e-4)", fall: 0.1}
    ref: 23
    group: alpha_ret
    label: Ret adapt
    colour: red
  - {name: alpha.ret.sum, ref: 24, group: alpha_ret, label: Ret input sum, colour: red}
  - {name: alpha.ret.relay, ref: 25, group: alpha_ret, label: Ret error relay, colour: green}
  - {name: alpha.ret.ff, ref: 26, group: alpha_ret, label: Ret feed-forward, colour: green}
  - {name: alpha.ret.error, ref: 27, group: alpha_ret, label: Ret swing error, colour: green}
  - {name: alpha.ret.setpoint, ref: 30, group: alpha_ret, label: Ret set point, colour: green}
  - {name: alpha.ret.stance_in, ref: 31, group: alpha_ret, label: Ret stance input, colour: blue}
  - {name: alpha.ret.sp_fw, iapp: "where(forward, 50 - iapp(alpha.pro.sp_fw), 0)", ref: 33, group: alpha_ret, label: Ret set point fw, colour: green}
  - {name: alpha.ret.sp_bw, iapp: "where(backward, 50 - iapp(alpha.pro.sp_bw), 0)", ref: 34, group: alpha_ret, label: Ret PEP bw, colour: green}
  - {name: alpha.o2.fw, ref: 35, group: alpha_ret, label: O2 fw, colour: blue}
  - {name: alpha.o2.bw, ref: 36, group: alpha_pro, label: O2 bw, colour: blue}

  # ======================= beta: levator =======================
  - {name: beta.lev.mn, ref: 41, group: beta_lev, label: Lev MN, colour: red}
  - {name: beta.lev.pmn, ref: 42, group: beta_lev, label: Lev PMN, colour: red}
  - name: beta.lev.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 6e-4, 3e-4)", fall: 0.1}
    ref: 43
    group: beta_lev
    label: Lev adapt
    colour: red
  - {name: beta.lev.sum, ref: 44, group: beta_lev, label: Lev input sum, colour: red}
  - {name: beta.lev.drive, ref: 45, group: beta_lev, label: Lev drive, colour: red}
  - {name: beta.lev.error, ref: 47, group: beta_lev, label: Lev error, colour: red}
  - {name: beta.lev.setpoint, ref: 50, group: beta_lev, label: Lev set point, colour: red}
  - {name: beta.lev.stance_in, ref: 51, group: beta_lev, label: Lev stance input (dead), colour: red}
  # ======================= beta: depressor =======================
  - {name: beta.dep.mn, ref: 61, group: beta_dep, label: Dep MN, colour: red}
  - {name: beta.dep.pmn, ref: 62, group: beta_dep, label: Dep PMN, colour: red}
  - name: beta.dep.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 1.1e-4, 1e-4)", fall: 0.1}
    ref: 63
    group: beta_dep
    label: Dep adapt
    colour: red
  - {name: beta.dep.sum, ref: 64, group: beta_dep, label: Dep input sum, colour: red}
  - {name: beta.dep.drive, ref: 65, group: beta_dep, label: Dep drive, colour: red}
  - {name: beta.dep.error, ref: 67, group: beta_dep, label: Dep error, colour: red}
  - {name: beta.dep.setpoint, ref: 70, group: beta_dep, label: Dep set point, colour: red}
  - {name: beta.dep.stance_in, ref: 71, group: beta_dep, label: Dep stance input (dead), colour: red}

  # ======================= gamma: flexor =======================
  - {name: gamma.flex.mn, ref: 81, group: gamma_flex, label: Flex MN, colour: red}
  - {name: gamma.flex.pmn, ref: 82, group: gamma_flex, label: Flex PMN, colour: red}
  - name: gamma.flex.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 9e-5, 1e-4)", fall: 0.1}
    ref: 83
    group: gamma_flex
    label: Flex adapt
    colour: red
  - {name: gamma.flex.sum, ref: 84, group: gamma_flex, label: Flex input sum, colour: red}
  - {name: gamma.flex.relay, ref: 85, group: gamma_flex, label: Flex error relay, colour: green}
  - {name: gamma.flex.ff, ref: 86, group: gamma_flex, label: Flex feed-forward, colour: green}
  - {name: gamma.flex.error, ref: 87, group: gamma_flex, label: Flex swing error, colour: green}
  - {name: gamma.flex.setpoint, ref: 90, group: gamma_flex, label: Flex set point, colour: green}
  - {name: gamma.flex.stance_in, ref: 91, group: gamma_flex, label: Flex stance input, colour: blue}
  - {name: gamma.flex.sp_fw, iapp: "where(forward, gamma_swing_sp, 0)", ref: 93, group: gamma_flex, label: Flex AEP fw, colour: green}
  - {name: gamma.flex.sp_bw, iapp: "where(backward, gamma_pep_bw, 0)", ref: 94, group: gamma_flex, label: Flex PEP bw, colour: green}
  - {name: gamma.o3.fw, ref: 95, group: gamma_flex, label: O3 fw, colour: blue}
  - {name: gamma.o3.bw, cm: 5, ref: 96, group: gamma_ext, label: O3 bw, colour: blue}
  # ======================= gamma: extensor =======================
  - {name: gamma.ext.mn, ref: 101, group: gamma_ext, label: Ext MN, colour: red}
  - {name: gamma.ext.pmn, ref: 102, group: gamma_ext, label: Ext PMN, colour: red}
  - name: gamma.ext.adapt
    kind: bandpass
    bandpass: {rise: "where(run, 5e-5, 1e-4)", fall: 0.1}
    ref: 103
    group: gamma_ext
    label: Ext adapt
    colour: red
  - {name: gamma.ext.sum, ref: 104, group: gamma_ext, label: Ext input sum, colour: red}
  - {name: gamma.ext.relay, ref: 105, group: gamma_ext, label: Ext error relay, colour: green}
  - {name: gamma.ext.ff, ref: 106, group: gamma_ext, label: Ext feed-forward, colour: green}
  - {name: gamma.ext.error, ref: 107, group: gamma_ext, label: Ext swing error, colour: green}
  - {name: gamma.ext.setpoint, ref: 110, group: gamma_ext, label: Ext set point, colour: green}
  - {name: gamma.ext.stance_in, ref: 111, group: gamma_ext, label: Ext stance input, colour: blue}
  - {name: gamma.ext.sp_fw, iapp: "where(forward, 50 - iapp(gamma.flex.sp_fw), 0)", ref: 113, group: gamma_ext, label: Ext set point fw, colour: green}
  - {name: gamma.ext.sp_bw, iapp: "where(backward, 50 - iapp(gamma.flex.sp_bw), 0)", ref: 114, group: gamma_ext, label: Ext set point bw, colour: green}
  - {name: gamma.o4.fw, ref: 115, group: gamma_ext, label: O4 fw, colour: blue}
  - {name: gamma.o4.bw, ref: 116, group: gamma_flex, label: O4 bw, colour: blue}

synapses:
  # ---------------- alpha protractor ----------------
  alpha.pro.pmn -> alpha.pro.mn: mn_w_pro
  alpha.pro.sum -> alpha.pro.pmn: 1
  alpha.ret.adapt -| alpha.pro.pmn: 5
  alpha.pro.pmn -> alpha.pro.adapt: 2 * cpg_freq
  alpha.pro.relay -> alpha.pro.sum: 1
  alpha.pro.ff -> alpha.pro.sum: 0.2           # "minimum constant output" 0.2 * 50 = 10 mV
  alpha.pro.stance_in -> alpha.pro.sum: 1
  alpha.pro.error -> alpha.pro.relay: 1
  alpha.pro.error -> alpha.pro.ff: 100         # saturates above ~0.5 mV of error
  alpha.pro.setpoint -> alpha.pro.error: 1
  alpha.sensor -| alpha.pro.error: 1
  state.stance_gate -| alpha.pro.error: 10     # swing controller silent in stance
  alpha.pro.sp_fw -> alpha.pro.setpoint: 1
  alpha.pro.sp_bw -> alpha.pro.setpoint: 1
  alpha.o1.fw -> alpha.pro.stance_in: 1
  alpha.o2.bw -> alpha.pro.stance_in: 1        # backward stance drives the protractor
  state.swing_gate -| alpha.pro.stance_in: 1
  fb.backward_copy -| alpha.pro.sp_fw: 10
  fb.forward_copy -| alpha.pro.sp_bw: 10
  ring.o1 -> alpha.o1.fw: 1
  fb.backward_copy -| alpha.o1.fw: 10
  ring.o1 -> alpha.o1.bw: 1
  fb.forward_copy -| alpha.o1.bw: 10
  # ---------------- alpha retractor ----------------
  alpha.ret.pmn -> alpha.ret.mn: mn_w_ret
  alpha.ret.sum -> alpha.ret.pmn: 1
  alpha.pro.adapt -| alpha.ret.pmn: 5
  alpha.ret.pmn -> alpha.ret.adapt: 2 * cpg_freq
  alpha.ret.relay -> alpha.ret.sum: 1
  alpha.ret.ff -> alpha.ret.sum: 0.2
  alpha.ret.stance_in -> alpha.ret.sum: 1
  alpha.ret.error -> alpha.ret.relay: 1
  alpha.ret.error -> alpha.ret.ff: 100
  alpha.ret.setpoint -> alpha.ret.error: 1
  alpha.sensor_anta -| alpha.ret.error: 1
  state.stance_gate -| alpha.ret.error: 10
  alpha.ret.sp_fw -> alpha.ret.setpoint: 1
  alpha.ret.sp_bw -> alpha.ret.setpoint: 1
  alpha.o1.bw -> alpha.ret.stance_in: 1
  alpha.o2.fw -> alpha.ret.stance_in: 1        # forward stance drives the retractor
  state.swing_gate -| alpha.ret.stance_in: 1
  fb.backward_copy -| alpha.ret.sp_fw: 10
  fb.forward_copy -| alpha.ret.sp_bw: 10
  ring.o2 -> alpha.o2.fw: 1
  fb.backward_copy -| alpha.o2.fw: 10
  ring.o2 -> alpha.o2.bw: 1
  fb.forward_copy -| alpha.o2.bw: 10

  # ---------------- beta levator ----------------
  beta.lev.pmn -> beta.lev.mn: mn_w_lev
  beta.lev.sum -> beta.lev.pmn: 1
  beta.dep.adapt -| beta.lev.pmn: 5
  beta.lev.pmn -> beta.lev.adapt: 2
  beta.lev.drive -> beta.lev.sum: 1
  beta.lev.stance_in -> beta.lev.sum: 1
  beta.lev.error -> beta.lev.drive: 1
  lift.pulse -> beta.lev.drive: 0.4 * swing_weight   # swing lift
  beta.lev.setpoint -> beta.lev.error: 1
  beta.sensor -| beta.lev.error: 1
  height.sp -> beta.lev.setpoint: 1
  # ---------------- beta depressor ----------------
  beta.dep.pmn -> beta.dep.mn: mn_w_dep
  beta.dep.sum -> beta.dep.pmn: 1
  beta.lev.adapt -| beta.dep.pmn: 5
  beta.dep.pmn -> beta.dep.adapt: 2
  beta.dep.drive -> beta.dep.sum: 1
  beta.dep.stance_in -> beta.dep.sum: 1
  beta.dep.error -> beta.dep.drive: 1
  lift.relay -| beta.dep.drive: 10                   # swing lift inhibits the depressor
  beta.dep.setpoint -> beta.dep.error: 1
  beta.sensor_anta -| beta.dep.error: 1
  height.sp_anta -> beta.dep.setpoint: 1

  # ---------------- gamma flexor ----------------
  gamma.flex.pmn -> gamma.flex.mn: mn_w_flex
  gamma.flex.sum -> gamma.flex.pmn: 1
  gamma.ext.adapt -| gamma.flex.pmn: 5
  gamma.flex.pmn -> gamma.flex.adapt: 0.5
  gamma.flex.relay -> gamma.flex.sum: 1
  gamma.flex.ff -> gamma.flex.sum: 0.2
  gamma.flex.stance_in -> gamma.flex.sum: 1
  gamma.flex.error -> gamma.flex.relay: 1
  gamma.flex.error -> gamma.flex.ff: 100
  gamma.flex.setpoint -> gamma.flex.error: 1
  gamma.sensor -| gamma.flex.error: 1
  state.stance_gate -| gamma.flex.error: 10
  gamma.flex.sp_fw -> gamma.flex.setpoint: 1
  gamma.flex.sp_bw -> gamma.flex.setpoint: 1
  gamma.o3.fw -> gamma.flex.stance_in: 1
  gamma.o4.bw -> gamma.flex.stance_in: 1
  state.swing_gate -| gamma.flex.stance_in: 1
  fb.backward_copy -| gamma.flex.sp_fw: 10
  fb.forward_copy -| gamma.flex.sp_bw: 10
  ring.o3 -> gamma.o3.fw: 1
  fb.backward_copy -| gamma.o3.fw: 10
  ring.o3 -> gamma.o3.bw: 1
  fb.forward_copy -| gamma.o3.bw: 10
  # ---------------- gamma extensor ----------------
  gamma.ext.pmn -> gamma.ext.mn: mn_w_ext
  gamma.ext.sum -> gamma.ext.pmn: 1
  gamma.flex.adapt -| gamma.ext.pmn: 5
  gamma.ext.pmn -> gamma.ext.adapt: 0.5
  gamma.ext.relay -> gamma.ext.sum: 1
  gamma.ext.ff -> gamma.ext.sum: 0.2
  gamma.ext.stance_in -> gamma.ext.sum: 1
  lift.pulse -> gamma.ext.sum: 3                      # swing lift extends the tibia
  gamma.ext.error -> gamma.ext.relay: 1
  gamma.ext.error -> gamma.ext.ff: 100
  gamma.ext.setpoint -> gamma.ext.error: 1
  gamma.sensor_anta -| gamma.ext.error: 1
  state.stance_gate -| gamma.ext.error: 10
  gamma.ext.sp_fw -> gamma.ext.setpoint: 1
  gamma.ext.sp_bw -> gamma.ext.setpoint: 1
  gamma.o3.bw -> gamma.ext.stance_in: 1
  gamma.o4.fw -> gamma.ext.stance_in: 1
  state.swing_gate -| gamma.ext.stance_in: 1
  fb.backward_copy -| gamma.ext.sp_fw: 10
  fb.forward_copy -| gamma.ext.sp_bw: 10
  ring.o4 -> gamma.o4.fw: 1
  fb.backward_copy -| gamma.o4.fw: 10
  ring.o4 -> gamma.o4.bw: 1
  fb.forward_copy -| gamma.o4.bw: 10
