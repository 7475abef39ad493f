# Hector, the hexapod robot of Schilling & Cruse (2020), as a rigid multibody.
#
# This file is the only place where Hector's numbers live; simulate/bodies/ only knows
# generic parts (boxes, cylinders, capsules, revolute joints, series-elastic drives).
#
# Conventions
#   units: m, kg, kg*m^2, rad, rad/s, N*m, s.
#   World: z up, ground plane z = 0. Every rigid part has a frame given in world coordinates
#   for each posture: `position` and a 3x3 row-major `rotation` that maps part-frame vectors
#   to world vectors. `com` and `inertia_diag` (about the COM, in part axes) and every shape's
#   `position`/`rotation` are in the part frame. Cylinders and capsules lie along their local
#   z axis; cylinder `length` is the full length, capsule `length` is the cylindrical part
#   without the two hemispherical caps.
#   Joints: revolute, anchor and axis in world coordinates per posture. The joint angle is
#   `angle[posture]` + the right-handed rotation of the `output` part relative to the other
#   part about `axis` (the authors' RobotSim hinge convention). `output: child` or `output:
#   parent` names which side of the parent->child tree edge is the authors' BodyOutput.
#
# Abbreviated sources (public repositories of the authors):
#   Hector.xml / StartingPosture.xml  hcruse/neuro_walknet GeometryXmls (default / start posture)
#   BioFlexRotatory.cpp, Universe.cpp malteschilling/hector RobotSim (drive law, ODE settings)
#   RobotF.py, LegF.py                hcruse/neuro_walknet Hector

name: hector
source: "Hector.xml and StartingPosture.xml (geometry, masses, inertias, shapes, joints); RobotSim sources (drive, physics)"

postures: [default, start]

# How the legs are laid out: sides, and segments from front to back. The analysis derives the
# ipsilateral, contralateral and diagonal relations from each leg's side and segment, and lists
# the legs in plot_order in footfall plots (the paper's order: right side first).
layout:
  sides: [left, right]
  segments: [front, middle, hind]
  plot_order: [FR, MR, HR, FL, ML, HL]

physics:
  source: "RobotSim Universe.cpp/Bodies.cpp: ODE at 1000 Hz, gravity -9.81, one friction coefficient 1.0 for all contacts, no restitution, no world damping; the controller advances the simulator by 10 ms per control tick. Self-collision is off here (see docs/body.md)."
  gravity: [0, 0, -9.81]
  # Our default step is 2 ms, the authors' 1 ms: the eight-velocity sweep gives the same gaits,
  # periods within 0.01 s and speeds within 1.3 % at both, and 2 ms runs 1.6x faster
  # (docs/body.md, deviation 14). `nwn run --physics-dt 0.001` runs the authors' step.
  physics_dt: 0.002
  reference_physics_dt: 0.001
  control_dt: 0.01
  ground: {friction: 1.0, restitution: 0.0}
  # PyBullet multiplies the two coefficients of a contact pair, so the robot's parts get 1.0
  # too: the effective coefficient is the ODE one, 1.0.
  parts: {friction: 1.0, restitution: 0.0, linear_damping: 0.0, angular_damping: 0.0}
  self_collision: false
  # The contact solver keeps PyBullet's defaults (cone friction, 50 iterations, every part
  # colliding with the ground). `friction: pyramid`, `solver_iterations: 10` and
  # `ground_contact: [main_body, tibia]` cut 21 % of PyBullet's work per step but shift the
  # borderline claims of Fig S2 (docs/body.md, "Speed of the closed loop"), so they stay off.

# `--posture random --seed K`: a start posture drawn per seed (not the authors'; nwn's test of
# the paper's claim that the patterns do not depend on the start). Alpha (protraction) and gamma
# (knee) are drawn uniformly around the walking posture `start`, then each leg's beta is solved
# so that its foot point (0.30 m down the tibia, on the ground in both postures) is back on the
# ground; the robot then stands `settle` seconds on its drives before the controller starts
# (2 s: the sag of the springs and the foot forces are still changing at 1 s).
# Ranges: alpha +-0.2 rad (11 deg) and gamma +-0.1 rad (6 deg)
# (docs/body.md, "Random start postures").
random_posture:
  source: "nwn: ranges chosen around StartingPosture.xml, see docs/body.md"
  around: start
  half_width: {alpha: 0.2, gamma: 0.1}
  level: beta
  level_range: 0.5
  settle: 2.0

# The point of each leg that stands on the ground: 0.30 m down the tibia (Hector.xml's foot; on
# the ground in both postures). Random postures level it; the analysis measures slips there.
foot: {segment: tibia, point: [0, -0.30, 0]}

# What the analysis counts as a fall, a stumble and a slip of Hector (nwn's thresholds, not the
# authors'; the manifest carries them and the analysis reads them from the run directory).
# Walking on flat ground the centre of mass stays 0.16-0.19 m above the ground and the body
# tilts less than 5 degrees (docs/body.md); a fall is the body down on the ground or tipped
# over by a third of a right angle. On flat ground at 10-50 mV every foot touches down within
# 0.63 s after its swing ends, and contacts after lift-off fall into the first 7 % or the last
# 9 % of a swing; a stumble is a swing outside those bounds, with margin. In one stance contact
# a foot slides up to 4-35 mm on flat ground (10-50 mV, 80 s; largest at 50 mV); a slip is more
# than that.
robustness:
  source: "nwn: thresholds chosen from flat-ground walks at 10, 30 and 50 mV (docs/body.md, 'Robustness')"
  fall: {min_height: 0.08, max_tilt: 0.6}          # m above the ground below the COM; rad roll or pitch
  stumble: {touchdown_within: 1.0, swing_window: [0.2, 0.8]}   # s after the swing; fractions of a swing
  slip: {distance: 0.05}                            # m a foot slides during one stance contact

actuator:
  source: "BioFlexRotatory.cpp PostSimulationStepUpdate: quadratic series-elastic drive; spring coefficient is the literal 855, damping and max torque the member defaults (the XML spring/damping values and the beta spring constants the controller sends are not used). Commands are 14-bit encoded in -pi..pi on the bus."
  model: series_elastic
  spring_coefficient: 855.0   # N*m/rad^2 in torque = k * t * |t|
  damping: 0.4                # N*m*s/rad
  max_torque: 15.0            # N*m
  command_limit: 3.141592653589793   # rad/s

# The bus between controller and drives. The drive sends every angle as round(angle/2pi * 16384)
# counts and reads a command count as count * 2pi/16384 (RadToEnc14Bit / Enc14BitToRad); the
# host maps counts -8192..8191 linearly onto -pi..pi both ways (Attribute.cpp with the protocol
# XMLs' ranges), rounding and clipping what it sends. Effect: the controller reads every angle
# about half a count (1.9e-4 rad) high, commands are floored to whole counts, and a reading
# never sits exactly on a set point (docs/body.md, "Bus encoding", and deviation 12).
bus_encoding:
  source: "RobotSim BioFlexRotatory.cpp RadToEnc14Bit/Enc14BitToRad; CommunicationInterface Attribute.cpp CreateTransmit/HandleRequestReply; BIOFLEX_ROTATORY_1_PROT.xml inputPosition/outputPosition and BIOFLEX_ROTATORY_CONTROL_1_PROT.xml desiredValue_ISC: float host -pi..pi, int16 client -8192..8191, limit true"
  enabled: false
  counts_per_turn: 16384
  client_range: [-8192, 8191]
  host_range: [-3.141592653589793, 3.141592653589793]

main_body:
  source: "Hector.xml RigidBody MainBody (mass, COM, inertia; RobotF.py agrees on mass and COM). The three trimesh parts are replaced by their axis-aligned bounding box; the six alpha motor housings are the XML's own cylinders."
  frame: {position: [0, 0, 0.2], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
  mass: 6.4
  com: [0.22, 0, 0.05]
  inertia_diag: [0.05, 0.05, 0.05]
  friction_anchor: false
  shapes:
    - {type: box, size: [0.94027, 0.21368, 0.156979], position: [0.298065, 0, 0.0649505], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [0.58359, 0.10171, 0.055772], rotation: [[0.15038, -0.98481, 0.086824], [0.85287, 0.17365, 0.4924], [-0.5, 0, 0.86603]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [0.58359, -0.10171, 0.055772], rotation: [[0.15038, 0.98481, 0.086824], [-0.85287, 0.17365, -0.4924], [-0.5, 0, 0.86603]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [0.218, 0.1022, 0.055772], rotation: [[0, -1, 0], [0.86603, 0, 0.5], [-0.5, 0, 0.86603]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [0.218, -0.1022, 0.055772], rotation: [[0, 1, 0], [-0.86603, 0, -0.5], [-0.5, 0, 0.86603]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [-0.013608, 0.099183, 0.055772], rotation: [[-0.366, -0.90631, -0.21131], [0.78489, -0.42262, 0.45315], [-0.5, 0, 0.86603]]}
    - {type: cylinder, radius: 0.026, length: 0.07, position: [-0.013608, -0.099183, 0.055772], rotation: [[-0.366, 0.90631, -0.21131], [-0.78489, -0.42262, -0.45315], [-0.5, 0, 0.86603]]}

# Legs in channel order. Every leg: coxa (0.03 m), femur (0.26 m), tibia (0.30 m), from the XML
# RigidBody InitialPosition/InitialRotation, MassOffset, InertiaTensor and primitives, and the
# XML Joint Anchor, Axis, InitialOutputAngle and BodyInput/BodyOutput. The tibia COM is the
# XML's; the controller's geometry parser puts it elsewhere (see docs/body.md). friction_anchor
# is a PyBullet contact option, set on the tibias (the parts that touch the ground).
legs:
  FL:
    name: front_left
    side: left
    segment: front
    source: "Hector.xml / StartingPosture.xml bodies FrontLeftLegCoxa, FrontLeftLegFemur, FrontLeftLegTibia and drives 17, 18, 19"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0.578, 0.07, 0.2], rotation: [[0.27872, 0.086824, 0.95644], [0.82259, 0.4924, -0.28441], [-0.49565, 0.86603, 0.065822]]}
          start: {position: [0.578, 0.07, 0.2], rotation: [[0.39611, 0.086824, 0.91409], [0.78057, 0.4924, -0.38503], [-0.48353, 0.86603, 0.12728]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, -0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, -0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [0.58636, 0.094678, 0.18513], rotation: [[0.2308, -0.17876, 0.95644], [0.87475, -0.39233, -0.28441], [0.42608, 0.90229, 0.065822]]}
          start: {position: [0.58988, 0.093417, 0.18549], rotation: [[0.30609, -0.26599, 0.91409], [0.86098, -0.33238, -0.38503], [0.40624, 0.90486, 0.12728]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, -0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [0.64637, 0.32211, 0.29591], rotation: [[0.27222, -0.10544, 0.95644], [0.95035, -0.12629, -0.28441], [0.15078, 0.98637, 0.065822]]}
          start: {position: [0.66947, 0.31727, 0.29112], rotation: [[0.3555, -0.19511, 0.91409], [0.91185, -0.14243, -0.38503], [0.20532, 0.97038, 0.12728]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, -0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0.578, 0.07, 0.2], start: [0.578, 0.07, 0.2]}
        axis: {default: [-0.086824, -0.4924, -0.86603], start: [-0.086824, -0.4924, -0.86603]}
        angle: {default: 0.33274, start: 0.4581}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [0.58636, 0.094678, 0.18513], start: [0.58988, 0.093417, 0.18549]}
        axis: {default: [-0.95644, 0.28441, -0.065822], start: [-0.91409, 0.38503, -0.12728]}
        angle: {default: -0.961, start: -0.9312}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [0.64637, 0.32211, 0.29591], start: [0.66947, 0.31727, 0.29112]}
        axis: {default: [-0.95644, 0.28441, -0.065822], start: [-0.91409, 0.38503, -0.12728]}
        angle: {default: -0.2895, start: -0.21347}
  FR:
    name: front_right
    side: right
    segment: front
    source: "Hector.xml / StartingPosture.xml bodies FrontRightLegCoxa, FrontRightLegFemur, FrontRightLegTibia and drives 33, 34, 35"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0.578, -0.07, 0.2], rotation: [[0.0075226, 0.086824, -0.9962], [-0.86896, -0.4924, -0.049478], [-0.49483, 0.86603, 0.071742]]}
          start: {position: [0.578, -0.07, 0.2], rotation: [[0.091965, 0.086824, -0.99197], [-0.86163, -0.4924, -0.12298], [-0.49913, 0.86603, 0.029527]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, 0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, 0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [0.57823, -0.096069, 0.18516], rotation: [[0.075803, 0.042999, -0.9962], [-0.89811, 0.43699, -0.049478], [0.4332, 0.89844, 0.071742]]}
          start: {position: [0.58076, -0.095849, 0.18503], rotation: [[0.12351, -0.027209, -0.99197], [-0.89175, 0.4355, -0.12298], [0.43535, 0.89978, 0.029527]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, 0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [0.59793, -0.32958, 0.29779], rotation: [[0.056388, 0.066448, -0.9962], [-0.99361, 0.10141, -0.049478], [0.097739, 0.99262, 0.071742]]}
          start: {position: [0.61287, -0.3277, 0.29822], rotation: [[0.12543, 0.016242, -0.99197], [-0.98655, 0.10765, -0.12298], [0.10479, 0.99406, 0.029527]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, 0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0.578, -0.07, 0.2], start: [0.578, -0.07, 0.2]}
        axis: {default: [-0.086824, 0.4924, -0.86603], start: [-0.086824, 0.4924, -0.86603]}
        angle: {default: -0.056731, start: -0.14163}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [0.57823, -0.096069, 0.18516], start: [0.58076, -0.095849, 0.18503]}
        axis: {default: [-0.9962, -0.049478, 0.071742], start: [-0.99197, -0.12298, 0.029527]}
        angle: {default: 0.96839, start: 0.97348}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [0.59793, -0.32958, 0.29779], start: [0.61287, -0.3277, 0.29822]}
        axis: {default: [-0.9962, -0.049478, 0.071742], start: [-0.99197, -0.12298, 0.029527]}
        angle: {default: 0.35113, start: 0.34561}
  ML:
    name: middle_left
    side: left
    segment: middle
    source: "Hector.xml / StartingPosture.xml bodies MiddleLeftLegCoxa, MiddleLeftLegFemur, MiddleLeftLegTibia and drives 49, 50, 51"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0.218, 0.07, 0.2], rotation: [[-0.27389, 0, 0.96176], [0.83291, 0.5, 0.2372], [-0.48088, 0.86603, -0.13695]]}
          start: {position: [0.218, 0.07, 0.2], rotation: [[-0.14097, 0, 0.99001], [0.85738, 0.5, 0.12208], [-0.49501, 0.86603, -0.070484]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, -0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, -0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [0.20978, 0.094987, 0.18557], rotation: [[-0.16119, 0.22144, 0.96176], [0.89442, -0.37915, 0.2372], [0.41717, 0.89845, -0.13695]]}
          start: {position: [0.21377, 0.095721, 0.18515], rotation: [[-0.080062, 0.11603, 0.99001], [0.89847, -0.42171, 0.12208], [0.43166, 0.89928, -0.070484]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, -0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [0.16787, 0.32754, 0.29404], rotation: [[-0.21766, 0.16625, 0.96176], [0.96542, -0.10821, 0.2372], [0.14351, 0.98013, -0.13695]]}
          start: {position: [0.19295, 0.32932, 0.29738], rotation: [[-0.11381, 0.083183, 0.99001], [0.98724, -0.10225, 0.12208], [0.11139, 0.99127, -0.070484]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, -0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0.218, 0.07, 0.2], start: [0.218, 0.07, 0.2]}
        axis: {default: [0, -0.5, -0.86603], start: [0, -0.5, -0.86603]}
        angle: {default: -0.27744, start: -0.14144}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [0.20978, 0.094987, 0.18557], start: [0.21377, 0.095721, 0.18515]}
        axis: {default: [-0.96176, -0.2372, 0.13695], start: [-0.99001, -0.12208, 0.070484]}
        angle: {default: -0.94158, start: -0.96679}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [0.16787, 0.32754, 0.29404], start: [0.19295, 0.32932, 0.29738]}
        axis: {default: [-0.96176, -0.2372, 0.13695], start: [-0.99001, -0.12208, 0.070484]}
        angle: {default: -0.28932, start: -0.33563}
  MR:
    name: middle_right
    side: right
    segment: middle
    source: "Hector.xml / StartingPosture.xml bodies MiddleRightLegCoxa, MiddleRightLegFemur, MiddleRightLegTibia and drives 65, 66, 67"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0.218, -0.07, 0.2], rotation: [[0, 0, -1], [-0.86603, -0.5, 0], [-0.5, 0.86603, 0]]}
          start: {position: [0.218, -0.07, 0.2], rotation: [[0.14097, 0, -0.99001], [-0.85738, -0.5, -0.12208], [-0.49501, 0.86603, -0.070484]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, 0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, 0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [0.218, -0.095981, 0.185], rotation: [[0, 0, -1], [-0.89971, 0.43649, 0], [0.43649, 0.89971, 0]]}
          start: {position: [0.22223, -0.095721, 0.18515], rotation: [[0.080062, -0.11603, -0.99001], [-0.89847, 0.42171, -0.12208], [0.43166, 0.89928, -0.070484]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, 0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [0.218, -0.32991, 0.29849], rotation: [[0, 0, -1], [-0.99496, 0.10032, 0], [0.10032, 0.99496, 0]]}
          start: {position: [0.24305, -0.32932, 0.29738], rotation: [[0.11381, -0.083183, -0.99001], [-0.98724, 0.10225, -0.12208], [0.11139, 0.99127, -0.070484]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, 0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0.218, -0.07, 0.2], start: [0.218, -0.07, 0.2]}
        axis: {default: [0, 0.5, -0.86603], start: [0, 0.5, -0.86603]}
        angle: {default: 0, start: -0.14144}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [0.218, -0.095981, 0.185], start: [0.22223, -0.095721, 0.18515]}
        axis: {default: [-1, 0, 0], start: [-0.99001, -0.12208, -0.070484]}
        angle: {default: 0.97529, start: 0.96679}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [0.218, -0.32991, 0.29849], start: [0.24305, -0.32932, 0.29738]}
        axis: {default: [-1, 0, 0], start: [-0.99001, -0.12208, -0.070484]}
        angle: {default: 0.35121, start: 0.33563}
  HL:
    name: hind_left
    side: left
    segment: hind
    source: "Hector.xml / StartingPosture.xml bodies HindLeftLegCoxa, HindLeftLegFemur, HindLeftLegTibia and drives 81, 82, 83"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0, 0.07, 0.2], rotation: [[0.11064, -0.21131, 0.97114], [0.89143, 0.45315, -0.0029535], [-0.43945, 0.86603, 0.2385]]}
          start: {position: [0, 0.07, 0.2], rotation: [[-0.025246, -0.21131, 0.97709], [0.88321, 0.45315, 0.12082], [-0.4683, 0.86603, 0.17519]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, 0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, 0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [0.0033191, 0.096743, 0.18682], rotation: [[-0.094906, -0.21883, 0.97114], [0.91258, -0.4089, -0.0029535], [0.39774, 0.88596, 0.2385]]}
          start: {position: [-0.00075737, 0.096496, 0.18595], rotation: [[-0.18476, -0.10561, 0.97709], [0.89012, -0.43941, 0.12082], [0.41658, 0.89206, 0.17519]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, 0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [-0.021356, 0.33401, 0.29023], rotation: [[-0.017803, -0.23785, 0.97114], [0.99624, -0.086625, -0.0029535], [0.084827, 0.96743, 0.2385]]}
          start: {position: [-0.048795, 0.32793, 0.29426], rotation: [[-0.13724, -0.16265, 0.97709], [0.9869, -0.1069, 0.12082], [0.084804, 0.98088, 0.17519]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, 0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0, 0.07, 0.2], start: [0, 0.07, 0.2]}
        axis: {default: [0.21131, -0.45315, -0.86603], start: [0.21131, -0.45315, -0.86603]}
        angle: {default: 0.0033141, start: -0.13595}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [0.0033191, 0.096743, 0.18682], start: [-0.00075737, 0.096496, 0.18595]}
        axis: {default: [0.97114, -0.0029535, 0.2385], start: [0.97709, 0.12082, 0.17519]}
        angle: {default: 0.89155, start: 0.93261}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [-0.021356, 0.33401, 0.29023], start: [-0.048795, 0.32793, 0.29426]}
        axis: {default: [0.97114, -0.0029535, 0.2385], start: [0.97709, 0.12082, 0.17519]}
        angle: {default: 0.33451, start: 0.35065}
  HR:
    name: hind_right
    side: right
    segment: hind
    source: "Hector.xml / StartingPosture.xml bodies HindRightLegCoxa, HindRightLegFemur, HindRightLegTibia and drives 97, 98, 99"
    segments:
      coxa:
        mass: 0.4
        com: [0.03, 0, 0]
        inertia_diag: [0.00314, 0.00316, 0.00159]
        friction_anchor: false
        frame:
          default: {position: [0, -0.07, 0.2], rotation: [[-0.15968, -0.21131, -0.96429], [-0.85812, -0.45315, 0.24141], [-0.48798, 0.86603, -0.10897]]}
          start: {position: [0, -0.07, 0.2], rotation: [[-0.28545, -0.21131, -0.93481], [-0.81879, -0.45315, 0.35246], [-0.49809, 0.86603, -0.043664]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0.03, 0, -0.00495], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
      femur:
        mass: 0.05
        com: [0.13, 0, -0.04117]
        inertia_diag: [0.001, 0.001, 0.001]
        friction_anchor: false
        frame:
          default: {position: [-0.0047905, -0.095744, 0.18536], rotation: [[-0.26471, 0.0089432, -0.96429], [-0.8645, 0.44086, 0.24141], [0.42727, 0.89753, -0.10897]]}
          start: {position: [-0.0085636, -0.094564, 0.18506], rotation: [[-0.33634, 0.11406, -0.93481], [-0.83908, 0.41438, 0.35246], [0.42757, 0.90293, -0.043664]]}
        shapes:
          - {type: capsule, radius: 0.006, length: 0.188, position: [0.13, 0, -0.04117], rotation: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}
      tibia:
        mass: 0.45
        com: [0, -0.03, 0]
        inertia_diag: [0.00968, 0.00795, 0.00294]
        friction_anchor: true
        frame:
          default: {position: [-0.073615, -0.32051, 0.29645], rotation: [[-0.25289, -0.078716, -0.96429], [-0.96146, 0.13162, 0.24141], [0.10791, 0.98817, -0.10897]]}
          start: {position: [-0.096012, -0.31273, 0.29622], rotation: [[-0.35491, 0.013293, -0.93481], [-0.92246, 0.15758, 0.35246], [0.15199, 0.98742, -0.043664]]}
        shapes:
          - {type: cylinder, radius: 0.026, length: 0.1068, position: [0, 0, -0.00495], rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}
          - {type: capsule, radius: 0.006, length: 0.288, position: [0, -0.147, 0], rotation: [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]}
    joints:
      alpha:
        parent: main_body
        child: coxa
        output: child
        anchor: {default: [0, -0.07, 0.2], start: [0, -0.07, 0.2]}
        axis: {default: [0.21131, 0.45315, -0.86603], start: [0.21131, 0.45315, -0.86603]}
        angle: {default: 0.27423, start: 0.40649}
      beta:
        parent: coxa
        child: femur
        output: child
        anchor: {default: [-0.0047905, -0.095744, 0.18536], start: [-0.0085636, -0.094564, 0.18506]}
        axis: {default: [0.96429, -0.24141, 0.10897], start: [0.93481, -0.35246, 0.043664]}
        angle: {default: -0.95743, start: -0.9642}
      gamma:
        parent: femur
        child: tibia
        output: parent
        anchor: {default: [-0.073615, -0.32051, 0.29645], start: [-0.096012, -0.31273, 0.29622]}
        axis: {default: [0.96429, -0.24141, 0.10897], start: [0.93481, -0.35246, 0.043664]}
        angle: {default: -0.33553, start: -0.28952}
