# Uneven ground: a height field drawn from a seed. Heights have a standard deviation of 1 cm
# and are correlated over 10 cm (exp(-r^2 / 2 l^2)), on a 2 cm grid. The start region (x < 1 m,
# where the robot stands) is level; the roughness grows to its full size over the next 10 cm.
# Beyond the extent lies the plane at the field's lowest point.
scene: rough
description: a height field of 1 cm standard deviation, correlated over 10 cm, from x = 1 m
source: "nwn: heights of the order of the feet's swing clearance, bumps a few feet wide"
extent: {x: [-1.5, 7.0], y: [-2.0, 2.0]}
ground:
  type: rough
  amplitude: 0.01
  correlation_length: 0.1
  seed: 1
  start: 1.0
  cell: 0.02
