nwn: 1
module: leg
description: >
  One leg controller of neuroWalknet (Schilling & Cruse 2020, Fig 2): three joint
  controllers with agonist/antagonist branches, swing/stance and forward/backward states,
  height net, ring net, coordination-rule senders and receivers, and the (inactive) Run/SRP
  units.  Each unit carries the reference unit number as `ref`.
# The parts are merged in this order.  The order matters for three things only:
#   - unit iapp expressions run in declaration order (sensors first, see body_mapping.yaml);
#   - conditions of one phase run in declaration order (pre: treadmill rule 5 (rules),
#     Run start-up (srp), pilocarpine (leg_states); post: standL display and load
#     read-outs (body_mapping), then the switches Q1..Q4 (leg_states));
#   - nothing else (synapse sums do not depend on where a synapse is written).
include:
  - body_mapping.yaml
  - swing_disturbance.yaml
  - leg_joints.yaml
  - height_net.yaml
  - ring.yaml
  - rules.yaml
  - srp.yaml
  - leg_states.yaml

# Per-instance parameters.  The defaults below are those of the front-left leg; the circuit
# (hexapod.yaml) gives every value for all six legs.
params:
  # --- identity ---
  leg_number: 0              # 1-based place in the instance list; prolong{k}_leg selects by it
  # --- geometry and sensor encoding ---
  o: 1                       # +1 left, -1 right
  h: 1                       # -1 hind legs, +1 otherwise
  alpha_offset: 0            # rad, added to both alpha angles
  offset: 0.5                # alpha encoding offset
  # --- switching thresholds (mV of the alpha sensor) ---
  aep: 40
  pep: 6
  aepload: 38
  loadthr: -1
  loadsign: 1
  # --- swing set points, swing lift ---
  gamma_aep: 30              # gamma swing set point, forward
  gamma_pep_bw: 40           # gamma swing set point, backward
  swing_weight: 12           # swing-lift gain onto the levator drive (x 0.4)
  swing_tau: 0.0018 * 0.5    # band-pass rise constant of the swing-lift pulse
  # --- motor output gains ---
  swing_beta_factor: 1.8
  fovel_stance: 0.00144 * 0.93
  fovel_swing_fw: 0.00176 * 0.85 * 0.9 * 0.98
  fovel_swing_bw: 0.00176 * 0.85 * 0.9 * 0.98 * 1.15
  # --- network variations ---
  cpg_freq: 1                # half-centre coupling 2 * cpg_freq
  shift_hind: 0              # ring-net shift (hind legs 1)
  # --- experiment flags (0/1) ---
  pilo: 0                    # pilocarpine + deafferentation
  deaff_only: 0              # rule-5c inputs cut ("deafferented only")
  frictW: 0                  # leg walks on a treadmill
  standL: 0                  # leg stands on a force transducer
  standL_alpha: 31           # constant sensor values of a standing leg (mV)
  standL_beta: 26
  standL_gamma: 31
  # --- curve walking (used when the global flag curve = 1) ---
  curve_alpha_sp: 50
  curve_gamma_sp: 45
  curve_theta: 0
  curve_vellocal: 1
  curve_aepload: 38
  curve_gamma_pep: 0         # 1: stance also ends when the gamma sensor exceeds 40
  # --- running (used when the global flag run = 1) ---
  run_w_pro: 1
  run_w_ret: 1
  run_w_lev: 1
  run_w_dep: 1
  run_w_flex: 1
  run_w_ext: 1
  run_startup: 0             # steps during which the depressor PMN is held at 10 mV
