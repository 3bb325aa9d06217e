# BeyondMimic's z-only terminations for tracking episodes, and KungFuAthlete's bad-tracking test
# with τ_bad = 3 s for episodes that started fallen (method.md §6): the smallest change to the
# baseline's terminations that leaves a fallen start time to get up. The paper's kfa_paper ends a
# tracking episode at its first bad step under the stricter 3-D tests instead (docs/recovery.md).
defaults:
  - beyondmimic
  - _self_
terms:
  anchor_height_error: {episodes: tracking}
  anchor_gravity_error: {episodes: tracking}
  body_height_error: {episodes: tracking}
  bad_tracking:
    episodes: recovery
    patience_s: 3.0  # τ_bad (s); the authors' 150 steps at 50 Hz
    pos_threshold: 0.5
    ori_threshold: 0.8
    body_threshold: 0.25
    bodies: [left_ankle_roll_link, right_ankle_roll_link, left_wrist_yaw_link, right_wrist_yaw_link]
