# holosoma's whole-body-tracking observation (what its WBT inference stack builds, and what
# kfa's onnx_policy builds for released holosoma files: kfa/policies/holosoma_onnx.py). Terms carry
# holosoma's names in holosoma's order (it concatenates its terms sorted by name): the `policy`
# group is the 154-d actor observation for the G1, so a policy trained with it (policy.onnx) runs
# unchanged in holosoma's inference stack. Noise (uniform ±, training only): holosoma's WBT values.
groups:
  policy:
    terms:
      actions: {type: last_pd_offset, action_scale: "${env.action_scale}"}  # J: action_scale · last action (rad)
      base_ang_vel: {noise: 0.2}                                   # 3: pelvis angular velocity, pelvis frame (rad/s)
      dof_pos: {type: joint_pos_rel, noise: 0.01}                  # J: joint positions − default pose (rad)
      dof_vel: {type: joint_vel, noise: 0.5}                       # J: joint velocities (rad/s)
      motion_command: {}                                           # 2J: reference joint positions and velocities
      motion_ref_ori_b: {type: motion_anchor_ori_b, noise: 0.05}   # 6: R(torso)ᵀ·R(reference torso), first two columns
  critic:  # privileged, noise-free (holosoma's critic terms)
    terms:
      actions: {type: last_pd_offset, action_scale: "${env.action_scale}"}
      base_ang_vel: {}
      base_lin_vel: {}
      dof_pos: {type: joint_pos_rel}
      dof_vel: {type: joint_vel}
      motion_command: {}
      motion_ref_ori_b: {type: motion_anchor_ori_b}
      motion_ref_pos_b: {type: motion_anchor_pos_b}
      robot_body_ori_b: {type: body_ori_b}
      robot_body_pos_b: {type: body_pos_b}
