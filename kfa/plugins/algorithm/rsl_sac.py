"""SAC through rsl-rl-lib's own ``OffPolicyRunner`` (no copy of SAC): rsl-rl 6.x's FlashSAC-style
SAC (categorical critics, reward normalisation, held exploration noise, n-step returns), a second
off-policy baseline beside ``fast_sac``. ``runner`` is rsl-rl's train_cfg, passed through except
for what kfa derives: the replay sizes from per-environment counts (``replay_steps_per_env``,
``warmup_steps_per_env``) and the actor's squashed action range from the robot's joint limits
(``action_bound``). kfa adds the logger, the run folder, the wall-clock budget, resumption and
``onnx_module`` (``policy.onnx``), as for ``rsl_ppo``.

The training env reports the observation before each automatic reset (``final_obs=True``), so
time-outs are bootstrapped from the true final state, never from the reset one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from kfa.errors import ParamError
from kfa.plugins.algorithm.rsl_ranges import RUNNER_RANGES
from kfa.ranges import ranged
from kfa.registry import deferred, register


@dataclass
class Params:
    max_iterations: int = ranged(100, ge=1)  # total iterations (a resumed run continues to this number)
    device: str = "cpu"
    max_time_s: Optional[float] = ranged(None, gt=0, unit="s")  # wall-clock budget: stop after the iteration that crosses it (null: none)
    save_every_s: Optional[float] = ranged(None, gt=0, unit="s")  # also a checkpoint once this long since the last (null: the step or iteration interval only)
    replay_steps_per_env: int = ranged(1000, ge=1)  # replay capacity = this × num_envs transitions
    warmup_steps_per_env: int = ranged(0, ge=0)  # uniform random actions for this many steps per env before the first update
    # squashed action bounds (env action units): null = per joint ±(largest distance from the default
    # pose to a joint limit) / env.action_scale; a number b: ±b for every joint
    action_bound: Optional[float] = ranged(None, gt=0)
    runner: dict[str, Any] = ranged(factory=dict, paths=RUNNER_RANGES)

    def __post_init__(self) -> None:
        if self.max_time_s is not None and self.max_time_s <= 0:
            raise ParamError("max_time_s", f"must be > 0 s or null, got {self.max_time_s}")
        if self.warmup_steps_per_env < 0:
            raise ParamError("warmup_steps_per_env", f"must be >= 0, got {self.warmup_steps_per_env}")
        if self.replay_steps_per_env < max(1, self.warmup_steps_per_env):
            raise ParamError("replay_steps_per_env", f"must be >= 1 and >= warmup_steps_per_env "
                                                     f"({self.warmup_steps_per_env}), got {self.replay_steps_per_env}")
        if self.action_bound is not None and self.action_bound <= 0:
            raise ParamError("action_bound", f"must be > 0 or null (joint limits), got {self.action_bound}")
        if "action_range" in ((self.runner.get("actor") or {}).get("distribution_cfg") or {}):
            raise ParamError("runner.actor.distribution_cfg.action_range", "kfa sets it from algo.action_bound; "
                                                                           "set algo.action_bound instead")
        alg = self.runner.get("algorithm") or {}
        for key, ours in (("replay_buffer_capacity", "replay_steps_per_env"),
                          ("num_warmup_transitions", "warmup_steps_per_env")):
            if key in alg:
                raise ParamError(f"runner.algorithm.{key}", f"kfa sets it from algo.{ours} × num_envs; "
                                                            f"set algo.{ours} instead")


@register("algorithm", "rsl_sac", params=Params)
def rsl_sac(params: Params, ctx: Any) -> Any:
    """SAC through rsl-rl-lib's own OffPolicyRunner (categorical critics, n-step returns), kfa's second off-policy baseline."""
    return deferred("kfa.plugins.algorithm._rsl_sac:RslSac")(params, ctx)  # torch loads only when the algorithm is used
