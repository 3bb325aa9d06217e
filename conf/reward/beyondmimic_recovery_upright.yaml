# beyondmimic_recovery with its six tracking terms paid only while 1_rc is clear (gate upright: the
# shoulders within τ_h of the reference height). Not a paper row: kfa's probe of what lying still
# earns. Lying under a still reference (969's default-pose pads) matches its zero body velocities,
# so the two velocity terms pay a fallen robot that keeps still (experiments/cpu_long/README.md).
defaults:
  - beyondmimic_recovery
  - _self_
terms:
  motion_global_anchor_position: {gate: upright}
  motion_global_anchor_orientation: {gate: upright}
  motion_relative_body_position: {gate: upright}
  motion_relative_body_orientation: {gate: upright}
  motion_global_body_linear_velocity: {gate: upright}
  motion_global_body_angular_velocity: {gate: upright}
