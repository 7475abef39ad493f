# A field of 60 blocks, 5-15 cm wide and 1-4 cm high, scattered over x = 1..5 m, |y| < 0.6 m,
# each turned at random about the vertical (seed 1).
scene: blocks
description: 60 blocks 5-15 cm wide and 1-4 cm high scattered over 4 m of the path
source: "nwn: obstacles lower than the feet's swing clearance, of about a foot's step size"
extent: {x: [-1.5, 7.0], y: [-2.0, 2.0]}
ground:
  type: blocks
  start: 1.0
  length: 4.0
  width: 1.2
  count: 60
  size: [0.05, 0.15]
  height: [0.01, 0.04]
  seed: 1
