nwn: 1
overlay: rough_30
description: >
  Beyond the paper: forward walking at 30 mV across rough ground (scene rough: a height field
  of 1 cm standard deviation, correlated over 10 cm, from x = 1 m). The network is the base
  circuit; only the world changes.
run:
  scene: rough
  velocity: 30
  duration: 60
