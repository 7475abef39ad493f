# The incline of slope.yaml, walked along its contour: the ground rises to the robot's left (+y).
scene: slope_across
description: walking across a 10 degree incline, uphill to the left (gravity tilted)
source: "nwn: issue 20 asks for slopes up, down and across"
incline: {angle: 10, direction: across}
ground: {type: flat}
