# Three ditches across the path, 5 cm wide and 10 cm deep, the first at x = 1 m, one every
# 0.8 m. A foot that lands in one finds no ground at the end of its swing.
scene: gaps
description: three ditches 5 cm wide and 10 cm deep across the path, one every 0.8 m from x = 1 m
source: "nwn: narrower than a step, wider than a foot (the tibia's tip has a 6 mm radius)"
extent: {x: [-1.5, 7.0], y: [-2.0, 2.0]}
ground: {type: gaps, start: 1.0, width: 0.05, depth: 0.1, count: 3, spacing: 0.8}
