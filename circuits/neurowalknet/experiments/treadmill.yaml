nwn: 1
overlay: treadmill
description: >
  All six legs walk on treadmills (frictW); unverified, no golden data.
instances:
  params:
    frictW: [1, 1, 1, 1, 1, 1]
