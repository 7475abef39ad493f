# The incline of slope.yaml, walked down (falling along +x).
scene: slope_down
description: walking down a 10 degree incline (gravity tilted; the trace is in the incline's frame)
source: "nwn: issue 20 asks for 10 degree slopes up and down"
incline: {angle: 10, direction: down}
ground: {type: flat}
