"""No training: run a holosoma whole-body-tracking ONNX policy (kfa.policies.holosoma_onnx): a
released file (154-d holosoma observation) or kfa's own ``policy.onnx`` (kfa.training.export; observation
rebuilt from its metadata ``obs_layout`` with kfa's terms, kfa.policies.kfa_onnx).

The run's robot is replaced by a copy with the policy's PD gains (``use_policy_gains``). With
``motion.path`` null, evaluation measures the policy against the clip it was trained on: for a
released file the reference baked into it; for a kfa export the motion file recorded at export
(kfa's shipped default when that was null), or, when that file is not here, the baked reference
(with a warning).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Optional

from kfa.errors import ConfigError
from kfa.motion.library import MotionLibrary
from kfa.policies.holosoma_onnx import HolosomaController, extract_motion, load_policy, policy_robot
from kfa.policies.kfa_onnx import KfaController, is_kfa_export, recorded_motion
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
        self.kfa_export = is_kfa_export(self.file)
        self.reference = "motion.path"
        if not ctx.cfg.motion.path and self.kfa_export:
            ctx.motion, self.reference = recorded_motion(self.file, ctx.robot)
        elif not ctx.cfg.motion.path:
            ctx.motion, self.reference = extract_motion(self.file, ctx.robot), "baked into the policy"
        elif not self.kfa_export and isinstance(ctx.motion, MotionLibrary):
            warnings.warn(f"{self.file.path.name}: the policy observes its own baked reference, whatever clip of "
                          f"{ctx.motion.source} evaluation measures against", stacklevel=2)
        elif not self.kfa_export:  # a kfa export observes the run's reference through kfa's terms
            baked = self.file.reference()
            if abs(ctx.motion.duration - (baked.num_frames - 1) / baked.fps) > 1e-6:
                warnings.warn(f"{self.file.path.name}: the policy observes its own baked reference "
                              f"({baked.num_frames} frames at {baked.fps:g} fps) but motion.path {ctx.motion.source} "
                              f"lasts {ctx.motion.duration:.2f} s; evaluation measures against motion.path", stacklevel=2)
        if self.kfa_export:
            self.controller = KfaController(self.file, ctx.robot)
            env = ctx.make_env(num_envs=1, training=False)
            try:  # an unknown term or a width that disagrees with obs_layout fails before any file is written
                self.controller.observation(env)
            finally:
                env.close()
        else:
            self.controller = HolosomaController(self.file, ctx.robot)

    def train(self) -> dict[str, Any]:
        return {"policy_file": str(self.file.path), "trained_iterations": self.file.metadata.get("iteration"),
                "gains": "policy" if self.params.use_policy_gains else "robot config",
                "reference": self.reference,
                "observation": "kfa terms from the file's obs_layout" if self.kfa_export else "holosoma 154-d"}

    def policy(self) -> HolosomaController | KfaController:
        return self.controller
