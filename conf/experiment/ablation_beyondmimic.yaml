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
