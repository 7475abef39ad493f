nwn: 1
overlay: amputate_ML
description: >
  Beyond the paper: forward walking at 30 mV after amputating the middle-left leg below the
  femur (its tibia is gone, so its foot never touches the ground; its controller, and its
  coupling to the neighbours through the coordination rules, keep running). The network is
  the base circuit; only the body changes.
run:
  velocity: 30
  duration: 60
  amputation: {ML: femur}
