# @package _global_
# Paper Table 3, row 4: ablation_recover + the feet-slip penalty, w = -5, 8 N contact threshold.
defaults:
  - ablation_recover

run_name: ablation_feet_slip_w5
reward:
  terms:
    feet_slip: {weight: -5.0, threshold: 8.0}
