seed: 0
run_name: recover_tracking_first
resume: null
robot:
  name: g1_29dof
  mjcf: null
  root_body: pelvis
  anchor_body: torso_link
  default_root_height: 0.76
  default_joint_pos:
    .*_hip_pitch_joint: -0.312
    .*_knee_joint: 0.669
    .*_ankle_pitch_joint: -0.363
    .*_shoulder_pitch_joint: 0.2
    left_shoulder_roll_joint: 0.2
    right_shoulder_roll_joint: -0.2
    .*_elbow_joint: 0.6
  actuators:
    hip_pitch_yaw_waist_yaw:
      joints:
      - .*_hip_pitch_joint
      - .*_hip_yaw_joint
      - waist_yaw_joint
      kp: 40.179
      kd: 2.558
      armature: 0.010178
      effort: 88.0
    hip_roll_knee:
      joints:
      - .*_hip_roll_joint
      - .*_knee_joint
      kp: 99.098
      kd: 6.309
      armature: 0.025102
      effort: 139.0
    ankle_waist_roll_pitch:
      joints:
      - .*_ankle_pitch_joint
      - .*_ankle_roll_joint
      - waist_roll_joint
      - waist_pitch_joint
      kp: 28.501
      kd: 1.814
      armature: 0.007219
      effort: 50.0
    shoulder_elbow_wrist_roll:
      joints:
      - .*_shoulder_.*_joint
      - .*_elbow_joint
      - .*_wrist_roll_joint
      kp: 14.251
      kd: 0.907
      armature: 0.00361
      effort: 25.0
    wrist_pitch_yaw:
      joints:
      - .*_wrist_pitch_joint
      - .*_wrist_yaw_joint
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
  feet_bodies:
  - left_ankle_roll_link
  - right_ankle_roll_link
  hand_bodies:
  - left_wrist_yaw_link
  - right_wrist_yaw_link
  shoulder_bodies:
  - left_shoulder_roll_link
  - right_shoulder_roll_link
  floor_geom: floor
motion:
  path: /work/shared/motions/kfa969_single_leg_stance_qpos.npz
  format: auto
  prepend_default_pose_s: 0.0
  append_default_pose_s: 0.0
  tags: []
  skip_bad: false
env:
  num_envs: 512
  physics_dt: 0.005
  decimation: 4
  episode_length_s: 10.0
  action_scale: 1.0
  num_threads: 2
  observation_noise: true
  nonfinite_qvel: 1000.0
  start_at_frame_zero_prob: 0.0
  freeze_at_frame_zero_prob: 0.0
  end_of_motion: timeout
  backend: mujoco
  device: cpu
  nconmax: 96
  njmax: 384
eval:
  num_trials: 6
  init_noise_scale: 0.5
  body_pos_threshold: 0.5
  ori_threshold: 0.8
  start_frame: 0
  max_frames: null
  continue_after_failure: false
  plot: true
  video: true
  video_frames: 150
  recovery_trials: 16
  recovery_seed: 1000003
  recovery_time_s: 10.0
  recovery_hold_s: 0.5
  recovered_termination: bad_tracking
  contact_force_threshold: 8.0
  contact_height_threshold: 0.03
  domain_rand: false
  push:
    magnitudes: []
    times_s:
    - 2.0
    directions_deg:
    - 0.0
    - 90.0
    - 180.0
    - 270.0
    window_s: 2.0
  clips: all
compute:
  device: cpu
  backend: mujoco
  num_envs: 512
  sim_threads: 2
  torch_threads: 2
  iterations: 250
  num_steps_per_env: 24
  save_interval: 250
  save_every_s: 600.0
  actor_hidden_dims:
  - 256
  - 128
  - 64
  critic_hidden_dims:
  - 256
  - 128
  - 64
  init_std: 0.5
  eval_trials: 6
  eval_recovery_trials: 16
  eval_recovery_time_s: 10.0
  eval_video: true
  eval_video_frames: 150
  grsi_states: 1024
  fast_sac:
    max_steps: 36000
    batch_size: 1024
    num_updates: 2
    num_atoms: 101
    gamma: 0.97
    tau: 0.125
    actor_hidden_dims:
    - 512
    - 256
    - 128
    critic_hidden_dims:
    - 512
    - 256
    - 128
    amp: false
    compile: false
    log_interval: 100
    save_interval: 3000
    num_envs: 256
reward:
  terms:
    motion_global_anchor_position:
      weight: 0.5
      std: 0.3
    motion_global_anchor_orientation:
      weight: 0.5
      std: 0.4
    motion_relative_body_position:
      weight: 1.0
      std: 0.3
    motion_relative_body_orientation:
      weight: 1.0
      std: 0.4
    motion_global_body_linear_velocity:
      weight: 1.0
      std: 1.0
    motion_global_body_angular_velocity:
      weight: 1.0
      std: 3.14
    action_rate:
      weight: -0.1
    dof_position_limits:
      weight: -10.0
      soft_ratio: 0.9
    undesired_contacts:
      weight: -0.1
      threshold: 1.0
    penalty_relative_shoulder_height:
      weight: -2.0
      gate: recovering
    penalty_xy_root_movement_before_stand:
      type: xy_root_movement
      weight: -1.0
      gate:
      - recovering
      - below_reference
    penalty_action_rate_before_stand:
      type: action_rate
      weight: -2.0
      gate:
      - recovering
      - below_reference
termination:
  terms:
    bad_tracking:
      patience_s: 3.0
      patience_episodes: recovery
      pos_threshold: 0.5
      ori_threshold: 0.8
      body_threshold: 0.25
      bodies:
      - left_ankle_roll_link
      - right_ankle_roll_link
      - left_wrist_yaw_link
      - right_wrist_yaw_link
observation:
  groups:
    policy:
      terms:
        motion_command: {}
        motion_anchor_pos_b:
          noise: 0.25
        motion_anchor_ori_b:
          noise: 0.05
        base_lin_vel:
          noise: 0.5
        base_ang_vel:
          noise: 0.2
        joint_pos_rel:
          noise: 0.01
        joint_vel:
          noise: 0.5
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
sampler:
  name: beyondmimic_adaptive
  bin_s: 1.0
  alpha: 0.001
  epsilon: 0.001
  uniform_ratio: 0.1
  kernel_size: 1
  kernel_lambda: 0.8
clip_sampler:
  name: uniform
init_state:
  name: reference
  joint_pos: 0.1
  root_pos:
  - 0.05
  - 0.05
  - 0.01
  root_rpy:
  - 0.1
  - 0.1
  - 0.2
  root_lin_vel:
  - 0.1
  - 0.1
  - 0.05
  root_ang_vel: 0.1
  scale: 1.0
recovery:
  p_reference: 0.5
  fallen:
    name: grsi
    path: null
    num_states: 1024
    seed: 0
    generate: {}
  shoulder_threshold: 0.5
  stand_epsilon: 0.1
  tracking_step_share: 0.8
  share_gain: 0.01
  p_reference_min: 0.05
  p_reference_max: 0.95
  fallen_starts_after_steps: 0
domain_rand:
  num_variants: 16
  events: {}
algo:
  name: rsl_ppo
  max_iterations: 250
  device: cpu
  max_time_s: null
  save_every_s: 600.0
  init_std_joint_reach: null
  advantage_normalization: per_episode_kind
  actor_normalizer_episodes: tracking
  init_from: outputs/cpu_long/kfa969_single_leg_stance_qpos/baseline_s0_part2/train/model_2999.pt
  init_from_learning_rate: source
  runner:
    num_steps_per_env: 24
    save_interval: 250
    obs_groups:
      actor:
      - policy
      critic:
      - critic
    check_for_nan: true
    algorithm:
      class_name: PPO
      num_learning_epochs: 5
      num_mini_batches: 4
      learning_rate: 0.001
      schedule: adaptive
      desired_kl: 0.01
      gamma: 0.99
      lam: 0.95
      entropy_coef: 0.005
      clip_param: 0.2
      value_loss_coef: 1.0
      use_clipped_value_loss: true
      max_grad_norm: 1.0
    actor:
      class_name: MLPModel
      hidden_dims:
      - 256
      - 128
      - 64
      activation: elu
      obs_normalization: true
      distribution_cfg:
        class_name: GaussianDistribution
        init_std: 0.5
    critic:
      class_name: MLPModel
      hidden_dims:
      - 256
      - 128
      - 64
      activation: elu
      obs_normalization: true
assist: {}
logger:
  name: none
requires: {}
