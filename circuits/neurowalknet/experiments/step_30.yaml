nwn: 1
overlay: step_30
description: >
  Beyond the paper: forward walking at 30 mV towards a step up of a third of the leg length
  (scene steps: 0.197 m at x = 1 m, higher than the main body clears the ground). The network
  is the base circuit; only the world changes.
run:
  scene: steps
  velocity: 30
  duration: 60
