# Laptop / 2-core budget: the default experiment trains for about 8 minutes. A demonstration,
# not the paper's numbers.
device: cpu
backend: mujoco  # env.backend: CPU MuJoCo (mujoco.rollout threads)
num_envs: 256
sim_threads: 2
torch_threads: 2
iterations: 300
num_steps_per_env: 24
save_interval: 50
save_every_s: null  # algo.save_every_s: a checkpoint at least this often (s); null: every save_interval only
actor_hidden_dims: [256, 128, 64]
critic_hidden_dims: [256, 128, 64]
init_std: 0.5
eval_trials: 6
eval_recovery_trials: 16
grsi_states: 1024
eval_recovery_time_s: 10.0
eval_video: true
eval_video_frames: 150
fast_sac:  # algo=fast_sac on 2 cores: about 8-10 min (experiments/learning: holds a standing clip, not yet a moving one)
  max_steps: 3000
  batch_size: 1024
  num_updates: 1
  num_atoms: 101
  # holosoma's base FastSAC values: a C51 critic's initial spread over [v_min, v_max] decays about as
  # gamma^(tau * updates), 7.5x faster than with the authors' 0.99 / 0.05 (python -m kfa.fastsac.sanity)
  gamma: 0.97
  tau: 0.125
  actor_hidden_dims: [512, 256, 128]
  critic_hidden_dims: [512, 256, 128]
  amp: false
  compile: false
  log_interval: 25
  save_interval: 1000
