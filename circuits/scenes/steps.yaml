# One step up across the path at x = 1 m (the front feet stand at x = 0.61-0.73 m), 0.197 m
# high: a third of Hector's leg (coxa 0.03 + femur 0.26 + tibia 0.30 = 0.59 m, hector.yaml).
# That is higher than the main body's box clears the ground when standing (0.168 m), so the box
# meets the step's edge before the hind legs can climb.
scene: steps
description: a step up of a third of the leg length (0.197 m) across the path at x = 1 m
source: "nwn: issue 20 asks for a step of a third of the leg length"
extent: {x: [-1.5, 7.0], y: [-2.0, 2.0]}
ground: {type: steps, start: 1.0, height: 0.197}
