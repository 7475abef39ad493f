nwn: 1
overlay: slope_down_50
description: >
  Beyond the paper: forward walking at 50 mV down a 10 degree incline (scene slope_down).
  The network is the base circuit; only the world changes.
run:
  scene: slope_down
  velocity: 50
  duration: 60
