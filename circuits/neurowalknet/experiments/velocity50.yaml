nwn: 1
overlay: velocity50
description: >
  Fast forward walking, global velocity 50 mV (golden scenario forward_air_fast).
units:
  override:
    velocity: {init: 50}
