# Paper-scale settings (BeyondMimic: 4096 environments, 30k iterations, 512-256-128 networks).
# The learner runs on CUDA; MuJoCo runs on the host CPUs with sim_threads threads.
device: cuda
backend: auto  # env.backend: MuJoCo Warp on the GPU when CUDA and mujoco-warp are there, else CPU MuJoCo
num_envs: 4096
sim_threads: 16
torch_threads: 4
iterations: 30000
num_steps_per_env: 24
save_interval: 500
save_every_s: 1800  # algo.save_every_s: a checkpoint at least every 30 min besides every save_interval
actor_hidden_dims: [512, 256, 128]
critic_hidden_dims: [512, 256, 128]
init_std: 1.0
eval_trials: 6
eval_recovery_trials: 64
grsi_states: 1024  # the authors' sizes: 1024 (969) and 8192
eval_recovery_time_s: 10.0
eval_video: true
eval_video_frames: 150
fast_sac:  # algo=fast_sac: the authors' sizes (method.md §7)
  max_steps: 50000
  batch_size: 8192
  num_updates: 4
  num_atoms: 501
  gamma: 0.99
  tau: 0.05
  actor_hidden_dims: [512, 256, 128]
  critic_hidden_dims: [768, 384, 192]
  amp: true
  compile: true
  log_interval: 100
  save_interval: 5000
