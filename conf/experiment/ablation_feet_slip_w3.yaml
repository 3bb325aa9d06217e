# @package _global_
# Paper Table 3, row 3: ablation_recover + the feet-slip penalty, w = -3, 8 N contact threshold.
defaults:
  - ablation_recover

run_name: ablation_feet_slip_w3
reward:
  terms:
    feet_slip: {weight: -3.0, threshold: 8.0}
