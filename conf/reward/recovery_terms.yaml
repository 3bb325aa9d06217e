# The recovery rewards r_rc (method.md §5), active only while 1_rc (|h_ref − h_robot| > τ_h); the two
# "before stand" terms also only while the shoulders are more than ε (recovery.stand_epsilon) below
# the reference (gate below_reference).
# Composed into the reward sets that train the recovery task (beyondmimic_recovery, kfa_paper).
terms:
  penalty_relative_shoulder_height: {weight: -2.0, gate: recovering}
  penalty_xy_root_movement_before_stand: {type: xy_root_movement, weight: -1.0, gate: [recovering, below_reference]}
  penalty_action_rate_before_stand: {type: action_rate, weight: -2.0, gate: [recovering, below_reference]}
