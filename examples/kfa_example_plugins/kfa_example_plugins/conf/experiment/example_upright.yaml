# @package _global_
# The BeyondMimic baseline with this package's reward set and an extra termination.
defaults:
  - ablation_beyondmimic
  - override /reward: with_upright_bonus

run_name: example_upright
termination:
  terms:
    torso_below: {height: 0.3, patience_s: 0.5}
