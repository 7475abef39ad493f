nwn: 1
overlay: forward
description: >
  Forward walking at 30 mV with the forward rule set (restates the circuit defaults).
params:
  forward: 1
  backward: 0
  run: 0
  R1a: 1
  R1b: 1
  R2i: 3
  R3i: 1
  R5i: 0.2
  R5iD: 0.2
  R5Pi: 0
  R2cf: 1
  R2cm: 1
  R2ch: 3
  R3cf: 1
  R3ch: 3
  R5c: 0.1
  R5cD: 0.1
  R5ch: 0.1
  R5chD: 0.1
  R5Pc: 0
modules:
  leg:
    units:
      override:
        fb.forward: {init: 110}
        fb.forward_copy: {init: 110}
        fb.backward: {init: 0}
        fb.backward_copy: {init: 0}
