# The recovery rewards r_rc (method.md §5), active only while 1_rc (|h_ref − h_robot| > τ_h).
# Composed into the reward sets that train the recovery task (beyondmimic_recovery, kfa_paper).
terms:
  penalty_relative_shoulder_height: {weight: -2.0, gate: recovering}
  penalty_xy_root_movement_before_stand: {weight: -1.0, gate: recovering}  # ε: recovery.stand_epsilon
  penalty_action_rate_before_stand: {weight: -2.0, gate: recovering}
