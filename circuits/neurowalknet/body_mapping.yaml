nwn: 1
module: leg
# Body mapping of one leg: the joint angles the body reports, their encoding into
# the six position-sensor units (rad -> mV), the load read-outs, and the three joint
# velocity commands.  Included FIRST by hexapod.yaml: the sensor units must be declared
# before every unit whose applied current reads iapp(sensor) (antagonist copies, the
# height net, the swing set points), because unit iapp expressions are evaluated in
# declaration order.

aliases:
  # motor-side ("hard") and joint-side (after the elastic element) angles in rad;
  # alpha carries the per-leg mounting offset, added to both angles before any use
  alpha_h: alpha.motor + alpha_offset
  alpha_e: alpha.joint + alpha_offset
  # torque proxy of the beta joint (forward block only, see leg_states.yaml)
  loadbeta: (beta.joint - beta.motor) * 100 * loadsign
  # stance/swing velocity gain of the motor output, chosen from this step's clipped state
  fovel: where(swing, where(backward, fovel_swing_bw * 0.72, fovel_swing_fw * 0.72), fovel_stance * 1.7)

units:
  # ---- body sensor channels (read once per 10 ms tick, constant over its 10 steps) ----
  - {name: alpha.motor, kind: input, sensor: alpha.motor_angle, group: body, label: alpha motor angle, colour: white}
  - {name: alpha.joint, kind: input, sensor: alpha.joint_angle, group: body, label: alpha joint angle, colour: white}
  - {name: beta.motor, kind: input, sensor: beta.motor_angle, group: body, label: beta motor angle, colour: white}
  - {name: beta.joint, kind: input, sensor: beta.joint_angle, group: body, label: beta joint angle, colour: white}
  - {name: gamma.motor, kind: input, sensor: gamma.motor_angle, group: body, label: gamma motor angle, colour: white}
  - {name: gamma.joint, kind: input, sensor: gamma.joint_angle, group: body, label: gamma joint angle, colour: white}

  # ---- position sensors: leaky units driven by the encoded angle (tau 4.5 ms) ----
  # alpha, protractor side: rises from rear to front on both body sides
  - name: alpha.sensor
    sign: inhibitory
    init: 55
    iapp: clip(where(standL, standL_alpha, (o * alpha_h + offset) * 50), 0, 50)
    ref: 8
    group: alpha_sensor
    label: alpha pos
    colour: green
  - name: alpha.sensor.exc            # Dale twin of unit 8 (its excitatory synapses)
    twin_of: alpha.sensor
    sign: excitatory
    ref: 8
    group: alpha_sensor
    label: alpha pos (exc)
    colour: green
  - name: alpha.sensor_anta
    sign: inhibitory
    init: 55
    iapp: 50 - iapp(alpha.sensor)
    ref: 28
    group: alpha_sensor
    label: 50 - alpha pos
    colour: green
  # beta, levator side; includes the 30 degree shift; pi written as 3.14
  - name: beta.sensor
    sign: inhibitory
    init: 55
    iapp: clip(where(standL, standL_beta, (-o * h * beta.motor - 3.14 / 6) * 50 / (3.14 / 3)), 0, 50)
    ref: 48
    group: beta_sensor
    label: beta pos
    colour: green
  - name: beta.sensor_anta
    sign: inhibitory
    init: 55
    iapp: 50 - iapp(beta.sensor)
    ref: 68
    group: beta_sensor
    label: 50 - beta pos
    colour: green
  # gamma, flexor side
  - name: gamma.sensor
    sign: inhibitory
    init: 55
    iapp: clip(where(standL, standL_gamma, (-o * h * gamma.motor * 0.5 + 0.5) * 50), 0, 50)
    ref: 88
    group: gamma_sensor
    label: gamma pos
    colour: green
  - name: gamma.sensor_anta
    sign: inhibitory
    init: 55
    iapp: 50 - iapp(gamma.sensor)
    ref: 108
    group: gamma_sensor
    label: 50 - gamma pos
    colour: green

  # ---- load read-outs: written after the clip (post), may exceed 50, read by no synapse ----
  - {name: load.alpha_pos, ref: 9, group: load_readout, label: alpha load +, colour: white}
  - {name: load.alpha_neg, ref: 29, group: load_readout, label: alpha load -, colour: white}
  - {name: load.beta_pos, ref: 49, group: load_readout, label: beta load +, colour: white}
  - {name: load.beta_neg, ref: 69, group: load_readout, label: beta load -, colour: white}
  - {name: load.gamma_pos, ref: 89, group: load_readout, label: gamma load +, colour: white}
  - {name: load.gamma_neg, ref: 109, group: load_readout, label: gamma load -, colour: white}

outputs:
  # joint velocity set points, summed over the 10 steps of a tick; legs that are deafferented
  # (pilo) or stand on a force transducer (standL) send nothing
  - name: alpha.vel
    command: alpha.velocity
    expr: o * (max(alpha.pro.mn, 0) - max(alpha.ret.mn, 0)) * fovel
    when: not (pilo or standL)
  - name: beta.vel
    command: beta.velocity
    expr: -o * h * (max(beta.lev.mn, 0) - max(beta.dep.mn, 0)) * fovel * swing_beta_factor
    when: not (pilo or standL)
  - name: gamma.vel
    command: gamma.velocity
    expr: -o * h * (max(gamma.flex.mn, 0) - max(gamma.ext.mn, 0)) * fovel
    when: not (pilo or standL)

conditions:
  # treadmill leg: the retractor MN is limited to 0.2 vel (before the motor output)
  - name: treadmill_mn_limit
    phase: after_clip
    when: frictW and alpha.ret.pmn > 0.2 * velocity
    set: {alpha.ret.mn: 0.2 * velocity}
  # leg standing on a force transducer: retractor MN shown as 0 below 7 mV of its PMN
  # (first post condition: runs right after the motor output)
  - name: standing_mn_display
    phase: post
    when: standL and alpha.ret.pmn < 7
    set: {alpha.ret.mn: 0}
  # load read-outs (reference order Q3: between the forward and the backward block; they
  # write only the read-out units, which no switch reads, so they commute with both)
  - name: load_readout
    phase: post
    set:
      load.alpha_pos: max((alpha_e - alpha_h) * 200 * loadsign, 0)
      load.alpha_neg: max(-((alpha_e - alpha_h) * 200 * loadsign), 0)
      load.beta_pos: max((beta.joint - beta.motor) * 100 * loadsign, 0)
      load.beta_neg: max(-((beta.joint - beta.motor) * 100 * loadsign), 0)
      load.gamma_pos: max((gamma.joint - gamma.motor) * 200 * loadsign, 0)
      load.gamma_neg: max(-((gamma.joint - gamma.motor) * 200 * loadsign), 0)
