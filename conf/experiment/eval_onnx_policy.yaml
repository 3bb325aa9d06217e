# @package _global_
# Evaluate a released holosoma ONNX policy on the clip baked into it (method.md §9 protocol):
#   python -m kfa.run +experiment=eval_onnx_policy algo.path=FILE.onnx
# No training. Add eval.continue_after_failure=true to keep running after a failure and report
# bad frames and the time back to tracking.
defaults:
  - override /algo: onnx_policy

run_name: eval_onnx_policy
motion:
  path: null  # null: the reference baked into the policy
eval:
  num_trials: 6
  init_noise_scale: 0.5
  continue_after_failure: false
