nwn: 1
overlay: amputate_middle
description: >
  Beyond the paper: forward walking at 30 mV after amputating both middle legs below the femur
  (as amputate_ML, on both sides): four legs remain to carry the body.
run:
  velocity: 30
  duration: 60
  amputation: {ML: femur, MR: femur}
