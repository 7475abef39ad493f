nwn: 1
module: leg
# Run mode: the Run unit and the SRP (intraleg coupling) subnetwork (pink in Fig 2).
# Everything here is silent in walking: the Run unit is clamped to 0, and the gate unit
# (driven by the leg-on unit) inhibits the SRP copies of the beta PMNs.  With the global
# param run = 1 the Run unit is clamped to 50: it co-activates the six PMNs, silences the
# sensory input sums, the coordination receivers and the rule-5 outputs, and opens the SRP.
# The Run parts are specified from the model description only (no golden data).

units:
  - name: srp.run
    clamp: where(run, 50, 0)
    sign: inhibitory
    ref: 321
    group: srp_run
    label: Run
    colour: pink
  - {name: srp.run.exc, twin_of: srp.run, sign: excitatory, ref: 321, group: srp_run, label: Run (exc), colour: pink}
  - {name: srp.integrator, cm: 80, ref: 313, group: srp_run, label: SRP integrator, colour: pink}
  - {name: srp.ret_drive, ref: 314, group: srp_run, label: SRP to Ret, colour: pink}
  - {name: srp.pro_drive, ref: 315, group: srp_run, label: SRP to Pro, colour: pink}
  - {name: srp.relay, ref: 316, group: srp_run, label: SRP relay, colour: pink}
  - {name: srp.lev_pro, cm: 10, ref: 317, group: srp_run, label: SRP Lev to Pro, colour: pink}
  - {name: srp.lev_copy, ref: 324, group: srp_run, label: SRP Lev copy, colour: pink}
  - {name: srp.dep_copy, ref: 325, group: srp_run, label: SRP Dep copy, colour: pink}
  - {name: srp.gate, ref: 326, group: srp_run, label: SRP gate, colour: pink}

synapses:
  # Run: co-activation of all premotor units
  srp.run.exc -> alpha.pro.pmn: 0.12
  srp.run.exc -> alpha.ret.pmn: 0.08
  srp.run.exc -> beta.lev.pmn: 0.06
  srp.run.exc -> beta.dep.pmn: 0.04
  srp.run.exc -> gamma.flex.pmn: 0.04
  srp.run.exc -> gamma.ext.pmn: 0.02
  # Run: sensory input sums off
  srp.run -| alpha.pro.sum: 10
  srp.run -| alpha.ret.sum: 10
  srp.run -| beta.lev.sum: 10
  srp.run -| beta.dep.sum: 10
  srp.run -| gamma.flex.sum: 10
  srp.run -| gamma.ext.sum: 10
  srp.run -| srp.gate: 10
  # SRP
  srp.dep_copy -> srp.integrator: 0.05
  srp.integrator -> srp.integrator: 0.9
  srp.integrator -> srp.ret_drive: 1
  bias.inh -| srp.ret_drive: 0.015
  srp.ret_drive -> alpha.ret.pmn: 100
  srp.dep_copy -> srp.pro_drive: 1
  srp.relay -| srp.pro_drive: 20
  srp.pro_drive -> alpha.pro.pmn: 20
  srp.ret_drive -> srp.relay: 1
  srp.lev_copy -> srp.lev_pro: 20
  srp.lev_pro -> alpha.pro.pmn: 3
  beta.lev.pmn -> srp.lev_copy: 1
  srp.gate -| srp.lev_copy: 10
  srp.lev_copy -> gamma.ext.pmn: 20
  beta.dep.pmn -> srp.dep_copy: 1
  srp.gate -| srp.dep_copy: 10
  srp.dep_copy -> gamma.flex.pmn: 20
  leg_on -> srp.gate: 1

conditions:
  # start-up of running (P5): depressor PMN held at 10 mV for a leg-specific time
  - name: run_startup
    phase: pre
    when: run and step < run_startup
    set: {beta.dep.pmn: 10}
  # mechanical stops in Run (O1), before the clip
  - name: run_stop_pro
    phase: before_clip
    when: run and alpha.sensor > 45
    set: {alpha.pro.mn: 0}
  - name: run_stop_ret
    phase: before_clip
    when: run and alpha.sensor < 10
    set: {alpha.ret.mn: 0}
  - name: run_stop_dep
    phase: before_clip
    when: run and beta.sensor < 20
    set: {beta.dep.mn: 0}
  - name: run_stop_flex
    phase: before_clip
    when: run and gamma.sensor > 36
    set: {gamma.flex.mn: 0}
