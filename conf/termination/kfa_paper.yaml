# KungFuAthlete's bad-tracking termination (method.md §6): a tracking episode ends at the first
# bad step; an episode that started fallen (recovery task) only after τ_bad = patience_s of
# consecutive bad steps, which leaves time to get up. Without recovery episodes
# (recovery=none) every episode ends at the first bad step.
terms:
  bad_tracking:
    patience_s: 3.0  # τ_bad (s); the authors' 150 steps at 50 Hz
    patience_episodes: recovery  # recovery: patience only in episodes that started fallen; all: the authors' variant
    pos_threshold: 0.5  # τ_pos (m), anchor (torso) position error, world frame
    ori_threshold: 0.8  # τ_ori, |Δ gravity_z| in the anchor frame
    body_threshold: 0.25  # τ_body (m), end effectors vs the re-anchored reference
    bodies: [left_ankle_roll_link, right_ankle_roll_link, left_wrist_yaw_link, right_wrist_yaw_link]
