# Seconds-long runs for tests and CI: every code path, no learning to speak of.
device: cpu
backend: mujoco  # env.backend: CPU MuJoCo (mujoco.rollout threads)
num_envs: 8
sim_threads: 1
torch_threads: 1
iterations: 2
num_steps_per_env: 24
save_interval: 1
actor_hidden_dims: [32, 32]
critic_hidden_dims: [32, 32]
init_std: 0.5
eval_trials: 2
eval_recovery_trials: 2
grsi_states: 32  # a small set: first use generates it in seconds
eval_recovery_time_s: 2.0
eval_video: false  # rendering the GIFs is half a smoke run's time; tests that check them set eval.video=true
eval_video_frames: 16  # and then render this many frames per GIF, not 150
fast_sac:
  max_steps: 20
  batch_size: 64
  num_updates: 2
  num_atoms: 11
  gamma: 0.99
  tau: 0.05
  actor_hidden_dims: [32, 32]
  critic_hidden_dims: [32, 32]
  amp: false
  compile: false
  log_interval: 5
  save_interval: 10
