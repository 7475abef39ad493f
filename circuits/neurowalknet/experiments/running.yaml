nwn: 1
overlay: running
description: >
  Running (paper S9 Video; unverified, no golden data): Run unit clamped to 50, Run MN
  gains and band-pass constants, running rule set (only rule 5P active).
params:
  forward: 1
  backward: 0
  run: 1
  R1a: 0
  R1b: 0
  R2i: 0
  R3i: 0
  R5i: 0
  R5iD: 0
  R5Pi: 0.4
  R2cf: 0
  R2cm: 0
  R2ch: 0
  R3cf: 0
  R3ch: 0
  R5c: 0
  R5cD: 0
  R5ch: 0
  R5chD: 0
  R5Pc: 0.3
