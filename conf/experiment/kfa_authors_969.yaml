# @package _global_
# The full method as the authors trained their released 969 policy (read from its ONNX metadata;
# method.md §5 and docs/recovery.md): the `kfa` row with their reward set (no 1_rc gate: the
# shoulder-height penalty acts at every step), their terminations, holosoma's motion command
# (2 s default-pose padding at both ends of the clip, episodes start at frame 0 with p = 0.2, the
# reference holds at frame 0 with p = 0.95 per step, the end of the clip ends the episode as a
# termination), holosoma's adaptive start sampler (`use_adaptive_timesteps_sampler: true`) and
# tracking : recovery 1 : 1. The reference init-state noise is already the authors'
# (`noise_to_initial_pose`, conf/init_state/reference.yaml). The paper's table is `+experiment=kfa`.
defaults:
  - kfa
  - override /reward: kfa_authors_969
  - override /termination: kfa_authors
  - override /sampler: beyondmimic_adaptive

run_name: kfa_authors_969
motion:
  prepend_default_pose_s: 2.0
  append_default_pose_s: 2.0
env:
  start_at_frame_zero_prob: 0.2
  freeze_at_frame_zero_prob: 0.95
  end_of_motion: terminate
