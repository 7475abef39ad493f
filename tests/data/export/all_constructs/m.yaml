nwn: 1
module: m
params: {g: 1.5, lim: 40}
ports: [out, inp]
units:
  - {name: s, kind: input, sensor: alpha.motor_angle}
  - {name: a, init: 1, cm: 3, iapp: "velocity * 0.1 + sin(s) * 2 + cos(s)"}
  - {name: b, sign: inhibitory, init: 5, max: 30, iapp: "where(a > 2, iapp(a) * 0.5, -1)"}
  - {name: b.exc, twin_of: b, sign: excitatory}
  - {name: c, kind: bandpass, bandpass: {rise: 0.01, fall: 0.1}, cm: 2, sign: excitatory}
  - {name: d, clamp: "clip(a * 3, 0, 20)", sign: excitatory}
  - {name: code, kind: population, size: 4, driver: "d / 4", sign: excitatory}
  - {name: code_inh, kind: population, size: 4, twin_of: code, sign: inhibitory}
  - {name: e, sign: excitatory}
  - {name: latch, kind: constant, init: 0}
  - {name: out}
  - {name: inp, sign: excitatory}
synapses:
  - a -> c: 2
    b -| a: 0.5
    b.exc -> e: 1
    c -> e: "g * (1 + 0.1 * abs(a - e))"
    a -> e: 0.3
    e -> out: 1
    inp -> a: 0.2
    d -> e: 0.05
    code_inh.1 -| e: 0.1
  - for: {i: 0..3}
    code.{i} -> e: 0.5 + i / 10
conditions:
  - {name: p1, phase: pre, when: "step > 5 and a > 1", iapp: {b: 7}, scale: {a -> e: 2}}
  - {name: p2, phase: before_clip, when: "e > 3 or not (a < 0.5)", set: {e: "min(e, lim) - 1"}}
  - {name: p3, phase: after_clip, when: "latch == 0 and t > 0.05", set: {latch: t}}
  - {name: p4, phase: post, set: {a: "max(a, 0.5) * where(step != 3, 1, 0.9)"}, iapp: {e: "abs(-a - b) / 2"}}
  - {name: p5, phase: after_injections, set: {inp: "min(inp, 5) - (inp <= 0.001) - (inp >= 100) - (inp == 4)"}}
injections:
  - {name: loop, source: e, target: d, gain: 0.01}
outputs:
  - {name: o, command: alpha.velocity, expr: "a * 0.001"}
