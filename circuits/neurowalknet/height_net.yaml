nwn: 1
module: leg
# Height net: the set point of the beta joint (body height), and the short-step unit.
# Included after body_mapping.yaml (its stance set point reads iapp(gamma.sensor)).
#   swing: set point 31 - 0.5 * alpha position (backward: of the antagonist copy)
#   stance: set point follows the gamma sensor, reduced by presynaptic inhibition whose
#           strength itself depends on gamma (modulated synapse const -> presyn)
#   levator set point = sum; depressor set point = 50 - sum

units:
  - {name: height.presyn, ref: 53, group: height_net, label: presyn. inhib., colour: blue}
  - {name: height.const, iapp: 50, ref: 54, group: height_net, label: 50 mV, colour: blue}
  - name: height.swing_sp
    iapp: where(backward, 31 - 0.5 * alpha.sensor_anta, 31 - 0.5 * alpha.sensor)
    ref: 55
    group: height_net
    label: swing height
    colour: green
  - {name: height.sp, ref: 58, group: height_net, label: height set point, colour: red}
  - {name: height.stance_sp, iapp: iapp(gamma.sensor), ref: 59, group: height_net, label: stance height, colour: blue}
  - {name: height.sp_anta, ref: 78, group: height_net, label: 50 - set point, colour: red}
  - {name: height.sp_copy, ref: 79, group: height_net, label: set point copy, colour: red}
  # short steps: active only when the local velocity is below ~5 mV
  - {name: short_step.gate, ref: 46, group: short_step, label: short steps, colour: green}
  - {name: short_step.slack, iapp: 50, ref: 66, group: short_step, label: 50 - local vel, colour: green}

synapses:
  # presynaptic inhibition: weight rewritten every step from this step's gamma sensor
  height.const -> height.presyn: 2.5 / (32 - 0.6 * iapp(gamma.sensor)) - 0.1
  state.stance.inh -| height.swing_sp: 1        # swing set point silenced in stance
  height.swing_sp -> height.sp: 1
  height.stance_sp -> height.sp: 1
  height.presyn -| height.stance_sp: 1
  state.swing.inh -| height.stance_sp: 1        # stance set point silenced in swing
  height.const -> height.sp_anta: 1
  height.sp_copy -| height.sp_anta: 1
  height.sp -> height.sp_copy: 1
  # short steps
  short_step.slack -> short_step.gate: 1
  bias.inh -| short_step.gate: 0.9
  vel.local.inh -| short_step.slack: vellocal
  short_step.gate -| lift.pulse: 80
