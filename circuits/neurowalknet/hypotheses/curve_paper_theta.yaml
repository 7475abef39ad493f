nwn: 1
overlay: curve_paper_theta
description: >
  The paper's curve-walking directions (Methods, "Negotiating curves"): theta = 5 for the
  inner front leg (75 +- 7.5 deg) and 0.25 * 5 for the outer front leg, instead of the
  reference implementation's 6 and -2.  Apply after experiments/curve.yaml.
instances:
  params:
    curve_theta: [0.25 * 5, 5, 0, 0, 0, 0]
