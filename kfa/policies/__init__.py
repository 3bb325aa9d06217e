"""Released (pre-trained) policies that kfa can run and evaluate without training."""

from kfa.policies.holosoma_onnx import (
    HolosomaController,
    HolosomaPolicy,
    PolicyFileError,
    PolicyReference,
    extract_motion,
    load_policy,
    policy_robot,
    write_extracted_motion,
)

__all__ = ["HolosomaController", "HolosomaPolicy", "PolicyFileError", "PolicyReference", "extract_motion",
           "load_policy", "policy_robot", "write_extracted_motion"]
