# Hours of training on a 2-core laptop: compute=cpu's sizes for ten times its budget (PPO 3000
# iterations = 18.4 M env-steps, FastSAC 30000 vectorised steps = 7.7 M transitions; 1.5-2 h
# each on 2 cores with nothing else running), with a checkpoint at least every 10 minutes so that
# a killed run loses at most that much (resume=<run folder> continues it). The sizes are
# compute=cpu's, not yet tuned for learning per wall-clock second. How to run it in the background:
# docs/long_runs.md.
defaults:
  - cpu
  - _self_
iterations: 3000
save_interval: 250
save_every_s: 600
fast_sac:
  max_steps: 30000
  save_interval: 5000
  log_interval: 100
