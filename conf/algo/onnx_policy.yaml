# No training: run a released holosoma whole-body-tracking ONNX policy (kfa/policies/holosoma_onnx.py).
# With motion.path null, the reference baked into the policy is the evaluation reference.
name: onnx_policy
path: null  # required: the .onnx file, e.g. algo.path=../shared/policies/kfa969_single_leg_stance.onnx
use_policy_gains: true  # PD gains from the file's kp/kd metadata (warns where they differ from robot config)
