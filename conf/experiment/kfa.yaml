# @package _global_
# The full KungFuAthlete method: ablation_recover with the paper's full reward table (kfa_paper:
# tracking terms, centre of mass, close feet, feet slip -2, root orientation, knee/ankle action
# rates and the r_rc recovery terms) and low-kinetic-energy sampling instead of BeyondMimic's.
defaults:
  - ablation_recover
  - override /reward: kfa_paper
  - override /sampler: low_kinetic_energy

run_name: kfa
