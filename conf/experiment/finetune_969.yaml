# @package _global_
# Fine-tune a released KungFuAthlete/holosoma FastSAC policy with kfa's training loop (docs/config.md#warm-start):
#   python -m kfa.run +experiment=finetune_969 algo.init_from=../shared/policies/kfa969_single_leg_stance.onnx
# kfa_authors_969 (the authors' rewards, terminations, motion command, recovery 1 : 1) with FastSAC,
# holosoma's 154-d observation and the actor, normaliser and action scale imported from the file.
# With motion.path null the run tracks the reference baked into the policy, which already carries
# the authors' 2 s default-pose padding, so kfa adds none. The critics start from nothing: the first
# algo.critic_warmup_updates updates train them with the actor frozen; the actor is then held near
# the released one by algo.anchor_weight (kfa's addition). Measured (experiments/finetune/README.md):
# without the anchor every setting tried declines within minutes of the actor moving; with it,
# seeds 0-2 over 30 minutes each keep tracking 6/6 and stand-up >= 15/16 at the start, middle and
# end. Budget: 30 min wall-clock.
defaults:
  - kfa_authors_969
  - override /algo: fast_sac
  - override /observation: holosoma_wbt

run_name: finetune_969
requires:
  algo.init_from: "the released policy, e.g. algo.init_from=../shared/policies/kfa969_single_leg_stance.onnx (or a kfa fast_sac run folder)"
motion:
  path: null  # null with an ONNX init_from: the reference baked into the policy
  prepend_default_pose_s: 0.0
  append_default_pose_s: 0.0
algo:
  actor_hidden_dims: [512, 256, 128]  # the released actor's sizes
  critic_warmup_updates: 500
  anchor_weight: 10.0  # + 10 * sum_j ((a - a_released) / scale_j)^2 in the actor loss
  max_steps: 1000000  # the wall-clock budget ends the run
  max_time_s: 1800
  support_from_reward: true
