# Unitree G1, 29 DoF (kfa/assets/robots/g1/g1_29dof.xml). Gains follow BeyondMimic's rule
# kp = I·ω², kd = 2ζIω (ω = 2π·10 rad/s, ζ = 2, I = armature); method.md §8.
name: g1_29dof
mjcf: null
root_body: pelvis
anchor_body: torso_link
default_root_height: 0.76
default_joint_pos:
  ".*_hip_pitch_joint": -0.312
  ".*_knee_joint": 0.669
  ".*_ankle_pitch_joint": -0.363
  ".*_shoulder_pitch_joint": 0.2
  "left_shoulder_roll_joint": 0.2
  "right_shoulder_roll_joint": -0.2
  ".*_elbow_joint": 0.6
actuators:
  hip_pitch_yaw_waist_yaw:
    joints: [".*_hip_pitch_joint", ".*_hip_yaw_joint", "waist_yaw_joint"]
    kp: 40.179
    kd: 2.558
    armature: 0.010178
    effort: 88.0
  hip_roll_knee:
    joints: [".*_hip_roll_joint", ".*_knee_joint"]
    kp: 99.098
    kd: 6.309
    armature: 0.025102
    effort: 139.0
  ankle_waist_roll_pitch:
    joints: [".*_ankle_pitch_joint", ".*_ankle_roll_joint", "waist_roll_joint", "waist_pitch_joint"]
    kp: 28.501
    kd: 1.814
    armature: 0.007219
    effort: 50.0
  shoulder_elbow_wrist_roll:
    joints: [".*_shoulder_.*_joint", ".*_elbow_joint", ".*_wrist_roll_joint"]
    kp: 14.251
    kd: 0.907
    armature: 0.003610
    effort: 25.0
  wrist_pitch_yaw:
    joints: [".*_wrist_pitch_joint", ".*_wrist_yaw_joint"]
    kp: 16.778
    kd: 1.068
    armature: 0.00425
    effort: 5.0
tracked_bodies:
  - pelvis
  - left_hip_roll_link
  - left_knee_link
  - left_ankle_roll_link
  - right_hip_roll_link
  - right_knee_link
  - right_ankle_roll_link
  - torso_link
  - left_shoulder_roll_link
  - left_elbow_link
  - left_wrist_yaw_link
  - right_shoulder_roll_link
  - right_elbow_link
  - right_wrist_yaw_link
feet_bodies: [left_ankle_roll_link, right_ankle_roll_link]
hand_bodies: [left_wrist_yaw_link, right_wrist_yaw_link]
shoulder_bodies: [left_shoulder_roll_link, right_shoulder_roll_link]
floor_geom: floor
