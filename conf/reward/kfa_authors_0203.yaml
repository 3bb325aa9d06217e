# The reward set of the authors' released fast-punch policy 0203 (method.md §5, "What the authors
# actually trained with"). Summed as weight·r·dt (dt = 0.02 s).
# No term is gated by 1_rc (as in kfa_authors_969: the authors list the recovery terms as ordinary
# terms); the "before stand" terms are gated by their own shoulder-height threshold ε = 0.1 m
# (`gate: below_reference`, `stand_epsilon`). Add `recovering` to their gate lists to reproduce the
# paper's 1_rc reading.
terms:
  motion_global_anchor_position: {weight: 1.0, std: 0.3}
  motion_global_anchor_orientation: {weight: 0.5, std: 0.4}
  motion_relative_body_position: {weight: 4.0, std: 0.3}
  motion_relative_body_orientation: {weight: 2.0, std: 0.4}
  motion_global_body_linear_velocity: {weight: 1.0, std: 1.0}
  motion_global_body_angular_velocity: {weight: 1.0, std: 3.14}
  action_rate: {weight: -1.0}
  action_rate_knee: {type: action_rate, weight: -0.5, joints: [".*_knee_joint"]}
  action_rate_ankle: {type: action_rate, weight: -0.5, joints: [".*_ankle_.*_joint"]}
  dof_position_limits: {weight: -100.0, soft_ratio: 0.9}
  undesired_contacts: {weight: -0.5, threshold: 1.0}
  feet_slip: {weight: -0.5, threshold: 5.0}
  root_feet_tracking_error: {weight: -10.0}
  # the authors' rule: single support = feet heights differ by > 5 cm; squared distance, σ 0.4
  motion_center_of_mass: {weight: 1.0, std: 0.4, unbalanced: height, height_gap: 0.05, squared: true}
  penalty_relative_shoulder_height: {weight: -2.0}
  penalty_relative_root_orientation: {weight: -0.5}
  # the authors' code measures the drift of the anchor (torso_link), not the pelvis
  penalty_xy_root_movement_before_stand: {type: xy_root_movement, weight: -1.0, gate: below_reference, stand_epsilon: 0.1, body: torso_link}
  penalty_action_rate_before_stand: {type: action_rate, weight: -2.0, gate: below_reference, stand_epsilon: 0.1}
