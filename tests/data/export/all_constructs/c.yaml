nwn: 1
# Every construct nwn exports, in a tiny circuit of two instances (tests/test_export_neuroml.py):
# all unit kinds, twins, currents, clamps, population codes, static, modulated and scaled synapses,
# conditions of every phase, every function and operator, injections and couplings with reset,
# a velocity schedule.
circuit: sink
description: every construct nwn exports, in a tiny two-instance circuit
dynamics: {dt: 0.001, steps_per_tick: 10, cm: 2, range: [0, 50], output_range: [0, 40], input_cap: 60}
include: [m.yaml]
units:
  - {name: velocity, kind: input, init: 10}
instances:
  module: m
  names: [FL, FR]
  params: {g: [1.5, 1.2]}
relations:
  contra: {roles: [left, right], pairs: [[FL, FR]]}
couplings:
  - {name: c1, relation: contra, both: true, source: out, target: inp, gain: 0.5, reset: true}
run: {body: frozen, posture: default, duration: 0.3, velocity: "0:10,0.1:25", velocity_input: velocity}
