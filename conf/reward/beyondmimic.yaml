# BeyondMimic's own reward set (its values; method.md §5, "BeyondMimic baseline reward set").
terms:
  motion_global_anchor_position: {weight: 0.5, std: 0.3}
  motion_global_anchor_orientation: {weight: 0.5, std: 0.4}
  motion_relative_body_position: {weight: 1.0, std: 0.3}
  motion_relative_body_orientation: {weight: 1.0, std: 0.4}
  motion_global_body_linear_velocity: {weight: 1.0, std: 1.0}
  motion_global_body_angular_velocity: {weight: 1.0, std: 3.14}
  action_rate: {weight: -0.1}
  dof_position_limits: {weight: -10.0, soft_ratio: 0.9}
  undesired_contacts:
    weight: -0.1
    threshold: 1.0
