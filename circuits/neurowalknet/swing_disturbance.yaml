nwn: 1
module: leg
# Swing prolongation: the reference's disturbance experiment, written as three parameter
# slots so that a run can be perturbed from the command line (`--set prolong1_leg=4 ...`)
# and swept (`nwn sweep --param prolong1_after=...`).  Dead by default (prolong{k}_leg = 0):
# every condition below then folds to false at compile time and is removed.
#
# Slot k acts on the leg whose `leg_number` (hexapod.yaml) equals the global parameter
# prolong{k}_leg.  The first swing of that leg that reaches its second half (forward:
# alpha sensor above 25 mV, backward: below) after prolong{k}_after seconds is held there
# for prolong{k}_by seconds: the protractor and depressor motor neurons (backward: the
# retractor and levator) are silenced after the clip, as in the reference, so the leg
# neither moves on nor comes down and its swing lasts about prolong{k}_by seconds longer.
# The latch unit prolong{k}.onset remembers when the hold began (0: not yet), so exactly one
# swing is disturbed per slot however long the run.  Included right after body_mapping.yaml
# so that these after-clip writes keep the reference's place, before the treadmill limit.

units:
  - for: {k: 1..3}
    name: prolong{k}.onset
    kind: constant
    init: 0
    group: disturbance
    label: prolong {k} onset (s)
    colour: white
    doc: time at which slot {k} began to hold this leg's swing; 0 until then

conditions:
  - for: {k: 1..3}
    name: prolong{k}.arm
    phase: after_clip
    when: >-
      leg_number == prolong{k}_leg and prolong{k}_by > 0 and prolong{k}.onset == 0
      and t > prolong{k}_after and swing
      and ((forward and alpha.sensor > 25) or (backward and alpha.sensor < 25))
    set:
      prolong{k}.onset: t
  - for: {k: 1..3}
    name: prolong{k}.hold_forward
    phase: after_clip
    when: >-
      leg_number == prolong{k}_leg and prolong{k}_by > 0 and forward
      and prolong{k}.onset > 0 and t < prolong{k}.onset + prolong{k}_by and swing
    set: {alpha.pro.mn: 0, beta.dep.mn: 0}
  - for: {k: 1..3}
    name: prolong{k}.hold_backward
    phase: after_clip
    when: >-
      leg_number == prolong{k}_leg and prolong{k}_by > 0 and backward
      and prolong{k}.onset > 0 and t < prolong{k}.onset + prolong{k}_by and swing
    set: {alpha.ret.mn: 0, beta.lev.mn: 0}
