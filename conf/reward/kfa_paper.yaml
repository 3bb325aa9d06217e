# The KungFuAthlete paper's tracking rewards (method.md §5) that kfa implements so far.
# Each term: {type: plugin (default = key), weight, plugin parameters}. Summed as w·r·dt.
terms:
  motion_global_anchor_position: {weight: 1.0, std: 0.3}
  motion_global_anchor_orientation: {weight: 0.5, std: 0.4}
  motion_relative_body_position: {weight: 4.0, std: 0.3}
  motion_relative_body_orientation: {weight: 2.0, std: 0.4}
  motion_global_body_linear_velocity: {weight: 1.0, std: 1.0}
  motion_global_body_angular_velocity: {weight: 1.0, std: 3.14}
  feet_slip: {weight: -2.0, threshold: 8.0}
  action_rate: {weight: -1.0}
  action_rate_knee: {type: action_rate, weight: -3.0, joints: [".*_knee_joint"]}
  action_rate_ankle: {type: action_rate, weight: -20.0, joints: [".*_ankle_.*_joint"]}
  dof_position_limits: {weight: -100.0, soft_ratio: 0.9}
  undesired_contacts: {weight: -0.5, threshold: 1.0}
