# @package _global_
# Paper Table 3, row 2: BeyondMimic + the recovery task. What changes from ablation_beyondmimic:
# - episodes start fallen (GRSI) with probability 0.5 (recovery=grsi);
# - the recovery rewards r_rc, active only while 1_rc (shoulder gap > τ_h): reward=beyondmimic_recovery;
# - KungFuAthlete's bad-tracking termination with τ_bad = 3 s in recovery episodes (BeyondMimic's
#   z-only terminations would end every fallen start at once);
# - the end of the clip ends the episode (a bootstrapped time-out), as the KungFuAthlete authors
#   run it: env.end_of_motion=restart is BeyondMimic's re-initialisation (docs/recovery.md).
defaults:
  - ablation_beyondmimic
  - override /reward: beyondmimic_recovery
  - override /termination: kfa_paper
  - override /recovery: grsi

run_name: ablation_recover
env:
  end_of_motion: timeout
