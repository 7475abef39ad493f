nwn: 1
module: leg
# Ring net (paper Fig 11): turns the local velocity into the stance velocities of the
# alpha joint (retractor, O2) and the gamma joint (flexor O3 / extensor O4), depending on
# the leg position delta.
#   delta (clamped every step) = 4.5 + 0.08 * alpha position + theta
#   layer 1 (code):  thermometer code of delta, 12 positions (the 13th is never written)
#   layer 2 (edge):  code_i - 2 code_(i+1): only the highest active position survives
#   layer 3 (inv):   1 mV bias minus the edge: vetoes every position except the edge
#   layer 4 (alpha): local vel * |sin((i + s) pi/12)| * 0.2, vetoed by layer 3 -> O2
#   layer 5 (gamma): local vel * |cos((i + s) pi/12)| * 0.2, vetoed by layer 3
#                    positions 0..6 -> O4 (extensor), 7..11 -> O3 (flexor), 12 unread
# pi is the literal 3.14; hind legs use the shift s = -1 and lose their last alpha weight.
# The box "local(theta)" (Fig 2) gives each leg its direction theta and its local velocity
# vel.local = vellocal * vel (curve walking: per-leg values, see hexapod.yaml curve_*).

params:
  # box "local(theta)" of Fig 2: per-leg walking direction and velocity factor
  theta: where(curve, curve_theta, 0)      # direction offset of this leg (spatial-code positions)
  vellocal: where(curve, curve_vellocal, 1)  # local velocity = vellocal * global velocity
  ring_shift: shift_hind                   # 1 for hind legs: s = -1

units:
  # ---- velocity: global velocity copy and the local(theta) box ----
  - {name: vel.in, iapp: velocity, ref: 180, group: velocity, label: vel, colour: white}
  - {name: vel.box, sign: excitatory, ref: 169, group: velocity, label: local(theta), colour: white}
  - {name: vel.box.inh, twin_of: vel.box, sign: inhibitory, ref: 169, group: velocity, label: local(theta) (inh), colour: white}
  - {name: vel.local, sign: excitatory, ref: 260, group: velocity, label: local vel, colour: white}
  - {name: vel.local.inh, twin_of: vel.local, sign: inhibitory, ref: 260, group: velocity, label: local vel (inh), colour: white}
  # ---- spatial code ----
  - name: ring.delta
    clamp: 4.5 + alpha.sensor * 0.08 + theta
    ref: 190
    group: ring_net
    label: delta (spatial coding)
    colour: blue
  - name: ring.code
    kind: population
    size: 12
    driver: ring.delta
    sign: excitatory
    ref: 201
    group: ring_net
    label: delta code
    colour: blue
  - {name: ring.code.12, sign: excitatory, ref: 213, group: ring_net, label: delta code 12 (never written), colour: blue}
  # Dale twins of the code units (positions 1..12 also veto the edge below them);
  # element 0 of the twin population has no synapse (position 0 has no edge below)
  - name: ring.code_inh
    kind: population
    size: 12
    twin_of: ring.code
    sign: inhibitory
    ref: 201
    group: ring_net
    label: delta code (inh)
    colour: blue
  - {name: ring.code_inh.12, twin_of: ring.code.12, sign: inhibitory, ref: 213, group: ring_net, label: delta code 12 (inh), colour: blue}
  - for: {i: 0..12}
    name: ring.edge.{i}
    ref: 221 + i
    group: ring_net
    label: edge {i}
    colour: blue
  - for: {i: 0..12}
    name: ring.inv.{i}
    ref: 241 + i
    group: ring_net
    label: veto {i}
    colour: blue
  - for: {i: 0..12}
    name: ring.alpha.{i}
    ref: 261 + i
    group: ring_net
    label: alpha {i}
    colour: blue
  - for: {i: 0..12}
    name: ring.gamma.{i}
    ref: 281 + i
    group: ring_net
    label: gamma {i}
    colour: blue
  - {name: ring.o1, ref: 191, group: ring_net, label: O1 protractor (unconnected), colour: blue}
  - {name: ring.o2, ref: 192, group: ring_net, label: O2 retractor, colour: blue}
  - {name: ring.o3, ref: 193, group: ring_net, label: O3 flexor, colour: blue}
  - {name: ring.o4, ref: 194, group: ring_net, label: O4 extensor, colour: blue}

synapses:
  - vel.in -> vel.box: 1
    vel.box -> vel.local: vellocal
  # the reference also keeps the synapse 8 -> 190, although the clamp overrides the sum
  - alpha.sensor.exc -> ring.delta: 0.08
  - for: {i: 0..12}
    ring.code.{i} -> ring.edge.{i}: 1
  - for: {i: 0..11}
    ring.code_inh.{i+1} -| ring.edge.{i}: 2
  - for: {i: 0..12}
    bias -> ring.inv.{i}: 1 / 50
    ring.edge.{i} -| ring.inv.{i}: 1
    vel.local -> ring.alpha.{i}: where(i == 12 and ring_shift, 0, abs(sin((i - ring_shift) * 3.14 / 12)) * 0.2)
    ring.inv.{i} -| ring.alpha.{i}: 20
    vel.local -> ring.gamma.{i}: abs(cos((i - ring_shift) * 3.14 / 12)) * 0.2
    ring.inv.{i} -| ring.gamma.{i}: 20
    ring.alpha.{i} -> ring.o2: 1
  - for: {i: 0..6}
    ring.gamma.{i} -> ring.o4: 1
  - for: {i: 7..11}
    ring.gamma.{i} -> ring.o3: 1
