# @package _global_
# Not a paper row: the BeyondMimic baseline plus the paper's feet-slip penalty (w = -5), tracking
# only. Shows an experiment adding a reward term to a reward set.
defaults:
  - ablation_beyondmimic

reward:
  terms:
    feet_slip: {weight: -5.0, threshold: 8.0}

run_name: beyondmimic_feet_slip_w5
