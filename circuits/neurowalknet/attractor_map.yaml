# The attractor map of `nwn figures --attractors` (docs/experiments.md, "Disturbances and the two
# tetrapod versions"): one swing of each leg prolonged, at each onset and by each duration, per
# velocity; the undisturbed run of each velocity gives the baseline version. 6 legs x 2 onsets x
# 3 durations x 3 velocities, 60 s each: about 5 minutes on 2 cores.
velocities: [15, 20, 25]          # mV
legs: [FL, FR, ML, MR, HL, HR]
onsets: [8, 14]                   # s: the first swing that reaches its second half after this is held
durations: [1, 4, 7]              # s
run_duration: 60                  # s per run
cycles: 1.5                       # the final version is read over the last 1.5 step periods
posture: start
disturbance:                      # the swing-prolongation slot of swing_disturbance.yaml the map drives
  leg_param: prolong1_leg         # global parameter: the disturbed leg, by its number
  after_param: prolong1_after     # global parameter: the onset time (s)
  by_param: prolong1_by           # global parameter: how long the swing is held (s)
  leg_number: leg_number          # instance parameter that numbers the legs
  onset_unit: prolong1.onset      # per-leg unit latching the time the hold began
