# The tracking env with BeyondMimic's own action scale, 0.25·effort/kp per joint (method.md §5).
defaults:
  - tracking
  - _self_

action_scale:
  ".*_hip_pitch_joint": 0.548
  ".*_hip_yaw_joint": 0.548
  "waist_yaw_joint": 0.548
  ".*_hip_roll_joint": 0.351
  ".*_knee_joint": 0.351
  ".*_ankle_.*_joint": 0.439
  "waist_roll_joint": 0.439
  "waist_pitch_joint": 0.439
  ".*_shoulder_.*_joint": 0.439
  ".*_elbow_joint": 0.439
  ".*_wrist_roll_joint": 0.439
  ".*_wrist_pitch_joint": 0.075
  ".*_wrist_yaw_joint": 0.075
