nwn: 1
overlay: decoupled_legs
description: >
  The hexapod without its interleg couplings: every leg is a closed network of its own, so one
  leg can be exported alone (nwn export --instances FL) and cross-checked in jNeuroML in a
  test's time (tests/test_export_neuroml.py).
couplings:
  remove: [rule1a, rule1b, rule2i, rule3i, rule5i, rule5iD, rule5Pi, rule2c, rule3c, rule5c, rule5cD, rule5ch, rule5chD,
           rule5Pc]
