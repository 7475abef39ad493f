# An incline of 10 degrees, rising in the walking direction (+x). Built by tilting gravity: on an
# infinite incline that is the same physics, and the trace's frame is the incline's (x up the
# slope, z normal to it), so heights and attitudes are measured against the ground.
scene: slope
description: walking up a 10 degree incline (gravity tilted; the trace is in the incline's frame)
source: "nwn: issue 20 asks for 10 degree slopes up and down"
incline: {angle: 10, direction: up}
ground: {type: flat}
