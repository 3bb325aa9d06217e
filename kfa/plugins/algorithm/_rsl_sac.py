"""The implementation of the ``rsl_sac`` algorithm plugin (``kfa/plugins/algorithm/rsl_sac.py``:
its parameters and registration, importable without torch): rsl-rl's OffPolicyRunner on the shared
base, with replay sizes per environment and tanh-squashed actions bounded by each joint's reach."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from kfa.errors import ConfigError
from kfa.plugins.algorithm._rsl_base import RslAlgorithm

# what rsl-rl's SAC.save() writes; a checkpoint without these was not written by SAC
_SAC_KEYS = ("actor_state_dict", "critic_state_dict", "target_critic_state_dict", "log_alpha",
             "actor_optimizer_state_dict", "critic_optimizer_state_dict", "alpha_optimizer_state_dict",
             "num_env_steps", "num_critic_updates")


class RslSac(RslAlgorithm):
    name = "rsl_sac"
    label = "SAC"
    runner_class = "OffPolicyRunner"
    final_obs = True  # SAC bootstraps time-outs from the true final observation

    def check_checkpoint(self, ckpt: Path, key: str) -> None:
        """A readable torch file with every entry rsl-rl's SAC saves (an rsl_ppo checkpoint is named).
        Memory-mapped: only the keys are read here, the tensors once, by the runner's own load."""
        try:
            saved = torch.load(ckpt, weights_only=False, map_location="cpu", mmap=True)
        except Exception as exc:
            raise ConfigError(f"{key}: {ckpt} is not a readable torch checkpoint ({type(exc).__name__})") from None
        missing = [k for k in _SAC_KEYS if not isinstance(saved, dict) or k not in saved]
        if missing:
            kind = "rsl_ppo" if isinstance(saved, dict) and "optimizer_state_dict" in saved else "another algorithm"
            keys = ", ".join(missing[:3]) + (", ..." if len(missing) > 3 else "")
            raise ConfigError(f"{key}: {ckpt} is not an rsl_sac checkpoint (written by {kind}: no {keys}); "
                              "algo=rsl_sac resumes only rsl_sac checkpoints")

    def action_bounds(self, env) -> np.ndarray:
        """(J,) half-width of the squashed action range around 0 (the default pose), env action units."""
        if self.p.action_bound is not None:
            return np.full(env.num_actions, float(self.p.action_bound))
        return env.robot.joint_reach / np.asarray(env.action_scale, float)

    def runner_cfg(self, env) -> dict[str, Any]:
        """rsl-rl's train_cfg: ``runner`` with the replay sizes for ``env.num_envs`` environments
        and the action bounds of ``env``'s robot."""
        cfg = super().runner_cfg(env)
        alg = cfg.setdefault("algorithm", {})
        alg["replay_buffer_capacity"] = int(self.p.replay_steps_per_env) * int(env.num_envs)
        alg["num_warmup_transitions"] = int(self.p.warmup_steps_per_env) * int(env.num_envs)
        bound = self.action_bounds(env)
        dist = cfg.setdefault("actor", {}).setdefault("distribution_cfg", {})
        dist["action_range"] = [(-bound).tolist(), bound.tolist()]
        return cfg

    def progress_postfix(self, loss: dict[str, float]) -> dict[str, str]:
        return {"updating": "yes" if loss else "warm-up"}

    def train_record(self, runner: Any, env: Any) -> dict[str, Any]:
        alg = runner.alg
        return {"replay_capacity": int(alg.storage.num_slots * alg.storage.num_envs),
                "warmup_transitions": int(alg.num_warmup_transitions),
                "gradient_updates": int(alg.num_critic_updates),  # critic steps (the actor: every 2nd)
                "action_bound": [round(float(x), 3) for x in self.action_bounds(env)]}
