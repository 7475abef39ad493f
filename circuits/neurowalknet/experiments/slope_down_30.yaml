nwn: 1
overlay: slope_down_30
description: >
  Beyond the paper: forward walking at 30 mV down a 10 degree incline (scene slope_down).
  The network is the base circuit; only the world changes.
run:
  scene: slope_down
  velocity: 30
  duration: 60
