nwn: 1
overlay: slope_up_50
description: >
  Beyond the paper: forward walking at 50 mV (the tripod on flat ground) up a 10 degree
  incline (scene slope). The network is the base circuit; only the world changes.
run:
  scene: slope
  velocity: 50
  duration: 60
