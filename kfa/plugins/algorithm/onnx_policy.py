"""No training: run a released holosoma whole-body-tracking ONNX policy (kfa.policies.holosoma_onnx).

The run's robot is replaced by a copy with the policy's PD gains (``use_policy_gains``), and, when
``motion.path`` is null, the run's motion by the reference baked into the policy, so evaluation
measures the policy against the clip it was trained on.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Optional

from kfa.errors import ConfigError
from kfa.policies.holosoma_onnx import HolosomaController, extract_motion, load_policy, policy_robot
from kfa.registry import register


@dataclass
class Params:
    path: Optional[str] = None  # the .onnx file (required)
    use_policy_gains: bool = True  # PD gains from the file's kp/kd metadata instead of robot config


@register("algorithm", "onnx_policy", params=Params)
class OnnxPolicy:
    trains = False

    def __init__(self, params: Params, ctx: Any) -> None:
        if not params.path:
            raise ConfigError("algo.path: missing; give the holosoma ONNX policy file (algo.path=FILE.onnx)")
        self.params = params
        self.file = load_policy(params.path)
        ctx.robot = policy_robot(ctx.robot, self.file, params.use_policy_gains)
        self.baked_motion = not ctx.cfg.motion.path
        if self.baked_motion:
            ctx.motion = extract_motion(self.file, ctx.robot)
        else:
            baked = self.file.reference()
            if abs(ctx.motion.duration - (baked.num_frames - 1) / baked.fps) > 1e-6:
                warnings.warn(f"{self.file.path.name}: the policy observes its own baked reference "
                              f"({baked.num_frames} frames at {baked.fps:g} fps) but motion.path {ctx.motion.source} "
                              f"lasts {ctx.motion.duration:.2f} s; evaluation measures against motion.path", stacklevel=2)
        self.controller = HolosomaController(self.file, ctx.robot)

    def train(self) -> dict[str, Any]:
        return {"policy_file": str(self.file.path), "trained_iterations": self.file.metadata.get("iteration"),
                "gains": "policy" if self.params.use_policy_gains else "robot config",
                "reference": "baked into the policy" if self.baked_motion else "motion.path"}

    def policy(self) -> HolosomaController:
        return self.controller
