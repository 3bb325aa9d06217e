# @package _global_
# kfa's recovery row that tracks at compute=cpu (not a paper row): ablation_recover, with
# - every episode starting from the reference for the first 6000 training control steps
#   (250 of compute=cpu's 300 PPO iterations), then fallen starts at a held share of 0.5 of the
#   env-steps in tracking episodes;
# - PPO aware of the episode kind: advantages standardised per kind, the actor's observation
#   statistics from tracking transitions only (docs/recovery.md).
# Seed 0 on the default motion tracks the whole clip, 6/6 (experiments/recovery/README.md); it does
# not stand up yet. rsl_ppo only: its two PPO options have no FastSAC counterpart.
defaults:
  - ablation_recover

run_name: recover_tracking_first
recovery:
  tracking_step_share: 0.5
  fallen_starts_after_steps: 6000
algo:
  advantage_normalization: per_episode_kind
  actor_normalizer_episodes: tracking
