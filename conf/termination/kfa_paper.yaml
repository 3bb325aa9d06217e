# KungFuAthlete's bad-tracking termination (method.md §6), first bad step (no recovery task).
terms:
  bad_tracking:
    patience_s: 0.0
    pos_threshold: 0.5
    ori_threshold: 0.8
    body_threshold: 0.25
