# The KungFuAthlete paper's full reward table (method.md §5; kfa's default reward set): the tracking
# rewards r_mt and penalties, and the recovery rewards r_rc. Each term: {type: plugin (default =
# key), weight, gate (one or a list of: always | recovering = only while 1_rc | below_reference |
# stood), stand_epsilon (ε of below_reference / stood; null: recovery.stand_epsilon), plugin parameters}.
# Summed as weight·r·dt (dt = 0.02 s).
# r_rc (penalty_relative_shoulder_height, penalty_xy_root_movement_before_stand,
# penalty_action_rate_before_stand; the paper's -2 / -1 / -2) come from recovery_terms.yaml with
# `gate: recovering`, the paper's 1_rc = |h_ref - h_robot| > τ_h; the two "before stand" terms also
# require the shoulders to be more than ε (recovery.stand_epsilon) below the reference.
defaults:
  - recovery_terms
  - _self_
terms:
  motion_global_anchor_position: {weight: 1.0, std: 0.3}
  motion_global_anchor_orientation: {weight: 0.5, std: 0.4}
  motion_relative_body_position: {weight: 4.0, std: 0.3}
  motion_relative_body_orientation: {weight: 2.0, std: 0.4}
  motion_global_body_linear_velocity: {weight: 1.0, std: 1.0}
  motion_global_body_angular_velocity: {weight: 1.0, std: 3.14}
  # 1_unbalanced: exactly one foot loaded (> 8 N); the paper's unsquared distance, σ_COM 0.4 (authors)
  motion_center_of_mass: {weight: 2.0, std: 0.4, unbalanced: contact, threshold: 8.0, squared: false}
  motion_close_feet: {weight: -1000.0, min_distance: 0.16}  # horizontal feet distance (m)
  feet_slip: {weight: -2.0, threshold: 8.0}
  penalty_relative_root_orientation: {weight: -1.0}
  action_rate: {weight: -1.0}
  action_rate_knee: {type: action_rate, weight: -3.0, joints: [".*_knee_joint"]}
  action_rate_ankle: {type: action_rate, weight: -20.0, joints: [".*_ankle_.*_joint"]}
  dof_position_limits: {weight: -100.0, soft_ratio: 0.9}
  undesired_contacts: {weight: -0.5, threshold: 1.0}
