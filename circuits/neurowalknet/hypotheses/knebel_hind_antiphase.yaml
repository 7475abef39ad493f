nwn: 1
overlay: knebel_hind_antiphase
description: >
  The smallest change of the rule-5 gains found to give the paper's Fig 8D pattern in KnMet
  (ipsilateral in phase, contralateral anti-phase; docs/notes/fig8_research_log.md section 4): the hind legs'
  beta anti-phase coupling 5chD five times stronger (0.1 -> 0.5) and the ipsilateral beta
  coupling 5iD 1.5 times stronger (0.2 -> 0.3).  KnMet then locks at a contralateral phase of
  0.53 (reference posture) or 0.50 (mirror-symmetric posture), period 5.9 s.  It does NOT keep
  Fig 8A-C: with these gains KnAll, KnPro and KnMes lose their all-in-phase pattern (the hind
  legs break away), and raising R5cD to restore it stops the front and middle legs in KnAll.
  The gains are global, so forward walking (where 5iD and 5chD are active) changes too.
  Apply after experiments/knebel_meta.yaml (and hypotheses/knebel_symmetry_break.yaml).
params:
  R5chD: 0.5
  R5iD: 0.3
