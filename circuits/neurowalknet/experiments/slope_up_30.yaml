nwn: 1
overlay: slope_up_30
description: >
  Beyond the paper: forward walking at 30 mV up a 10 degree incline (scene slope: gravity
  tilted, the trace in the incline's frame). The network is the base circuit; only the world
  changes.
run:
  scene: slope
  velocity: 30
  duration: 60
