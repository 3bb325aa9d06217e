# The reward set of the authors' released single-leg-stance policy 969 (method.md §5, "What the
# authors actually trained with"; read from the experiment_config embedded in its ONNX file).
# Summed as weight·r·dt (dt = 0.02 s).
# No term is gated by 1_rc here: the authors' config lists the recovery terms as ordinary terms (no
# gate or tag), so the shoulder-height and root-orientation penalties act in every step of every
# episode; the "before stand" / "after stand" terms are gated by their own shoulder-height
# threshold ε (the authors' `threshold`; kfa's `stand_epsilon`): `gate: below_reference` = shoulders
# more than ε below the reference, `gate: stood` = at most ε.
# (The paper's table instead gates r_rc by 1_rc: add `recovering` to a term's gate list to reproduce that.)
# The authors' stand test uses ‖Δz‖ over the two shoulders; kfa's is the mean gap (≈ ‖Δz‖/√2).
terms:
  motion_global_anchor_position: {weight: 1.0, std: 0.3}
  motion_global_anchor_orientation: {weight: 0.5, std: 0.4}
  motion_relative_body_position: {weight: 4.0, std: 0.3}
  motion_relative_body_orientation: {weight: 2.0, std: 0.4}
  motion_global_body_linear_velocity: {weight: 1.0, std: 1.0}
  motion_global_body_angular_velocity: {weight: 1.0, std: 3.14}
  action_rate: {weight: -1.0}
  action_acceleration: {weight: -0.5}
  dof_position_limits: {weight: -100.0, soft_ratio: 0.9}
  undesired_contacts: {weight: -0.5, threshold: 1.0}
  penalty_relative_shoulder_height: {weight: -2.0}
  penalty_relative_root_orientation: {weight: -0.25}
  # the authors' code measures the drift of the anchor (torso_link), not the pelvis
  penalty_xy_root_movement_before_stand: {type: xy_root_movement, weight: -1.0, gate: below_reference, stand_epsilon: 0.1, body: torso_link}
  penalty_action_rate_before_stand: {type: action_rate, weight: -2.0, gate: below_reference, stand_epsilon: 0.1}
  # ε 0.1 m is the authors' value; their contact threshold is not in the config: 5 N, as in 0203
  feet_slip_after_stand: {type: feet_slip, weight: -1.0, gate: stood, stand_epsilon: 0.1, threshold: 5.0}
  # ε 0.01 m: penalise drift only once the shoulder height is tracked to within 1 cm
  penalty_xy_root_movement_after_stand: {type: xy_root_movement, weight: -1.0, gate: stood, stand_epsilon: 0.01, body: torso_link}
