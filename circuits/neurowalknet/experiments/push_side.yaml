nwn: 1
overlay: push_side
description: >
  Beyond the paper: forward walking at 30 mV on flat ground, pushed sideways (to the left,
  +y) at 20 s with 100 N for 0.3 s (30 N s; the robot weighs 116 N) on the main body's centre
  of mass. Change the push with --set push.force.y=..., push.at=..., push.duration=...
run:
  velocity: 30
  duration: 60
  push: {at: 20, duration: 0.3, force: [0, 100, 0]}
