# @package _global_
# Paper Table 3, row 1: the BeyondMimic baseline — its rewards, z-only terminations and adaptive
# sampling, tracking only (no recovery task, no feet-slip term). PPO through rsl-rl.
defaults:
  - override /reward: beyondmimic
  - override /termination: beyondmimic
  - override /sampler: beyondmimic_adaptive
  - override /init_state: reference
  - override /algo: rsl_ppo

run_name: ablation_beyondmimic
env:
  # BeyondMimic: the end of the clip re-initialises the robot at a newly sampled frame and the
  # episode goes on (no time-out)
  end_of_motion: restart
  # action scale 1.0, as the KungFuAthlete authors ran every row; BeyondMimic's own per-joint scale
  # (0.25·effort/kp) is env=tracking_beyondmimic_action_scale
