# BeyondMimic's observation groups. Each term: {type (default = key), noise (uniform ±, added in
# training when env.observation_noise is true)}. The actor reads `policy`, the critic `critic`
# (see algo.runner.obs_groups).
groups:
  policy:
    terms:
      motion_command: {}
      motion_anchor_pos_b: {noise: 0.25}
      motion_anchor_ori_b: {noise: 0.05}
      base_lin_vel: {noise: 0.5}
      base_ang_vel: {noise: 0.2}
      joint_pos_rel: {noise: 0.01}
      joint_vel: {noise: 0.5}
      last_action: {}
  critic:
    terms:
      motion_command: {}
      motion_anchor_pos_b: {}
      motion_anchor_ori_b: {}
      body_pos_b: {}
      body_ori_b: {}
      base_lin_vel: {}
      base_ang_vel: {}
      joint_pos_rel: {}
      joint_vel: {}
      last_action: {}
