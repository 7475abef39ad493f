nwn: 1
overlay: backward
description: >
  Backward walking (paper Fig 7): the forward/backward pair starts in the backward state,
  backward set points and swing gain, rules 1, 2i and 2c only (rules 3 and 5 off).
params:
  forward: 0
  backward: 1
  R3i: 0
  R3cf: 0
  R3ch: 0
  R5i: 0
  R5iD: 0
  R5c: 0
  R5cD: 0
  R5ch: 0
  R5chD: 0
modules:
  leg:
    units:
      override:
        fb.forward: {init: 0}
        fb.forward_copy: {init: 0}
        fb.backward: {init: 110}
        fb.backward_copy: {init: 110}
