# Hours of training on a 2-core laptop, sizes chosen by measurement (experiments/cpu_long/sizes.md:
# each candidate got the same 15 minutes on the same task, alone on 2 cores):
# - PPO: 512 envs × 24 steps (12 288 env-steps per iteration), compute=cpu's 256-128-64 networks;
#   3000 iterations = 36.9 M env-steps, 2-3 h (on the 969 clip about 3 h). 512 envs gave 12 % more env-steps/s than 256
#   and the lowest E_mpboe; 128 envs, 48 steps per env and 512-256-128 networks learnt no faster.
# - FastSAC: 256 envs, batch 1024, two critic updates per env step; 36 000 vectorised steps =
#   9.2 M transitions, about 2 h. Two updates per step learnt faster than one (training episodes
#   196 against 113 steps after 15 min); batch 4096 and 512 envs learnt slower.
# A checkpoint at least every 10 minutes, so a killed run loses at most that much (resume=<run
# folder> continues it). How to run it in the background: docs/long_runs.md.
defaults:
  - cpu
  - _self_
num_envs: 512
iterations: 3000
save_interval: 250
save_every_s: 600
fast_sac:
  num_envs: 256
  num_updates: 2
  max_steps: 36000
  save_interval: 3000
  log_interval: 100
