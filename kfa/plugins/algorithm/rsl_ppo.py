"""PPO through rsl-rl-lib's own ``OnPolicyRunner`` (no copy of PPO). ``runner`` is rsl-rl's
train_cfg; kfa adds the logger, the run folder and resumption."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from kfa.plugins.algorithm.rsl_ranges import RUNNER_RANGES
from kfa.ranges import ranged
from kfa.registry import deferred, register

ADVANTAGE_NORMALIZATION = ("batch", "per_episode_kind")
ACTOR_NORMALIZER_EPISODES = ("all", "tracking")
INIT_FROM_LEARNING_RATE = ("source", "preset")


@dataclass
class Params:
    max_iterations: int = ranged(100, ge=1)  # total iterations (a resumed run continues to this number)
    device: str = "cpu"
    max_time_s: Optional[float] = ranged(None, gt=0, unit="s")  # wall-clock budget: stop after the iteration that crosses it (null: none)
    save_every_s: Optional[float] = ranged(None, gt=0, unit="s")  # also a checkpoint once this long since the last (null: the step or iteration interval only)
    # the actor's initial std per joint: this × the joint's reach (rad, default pose to its farthest
    # limit) / env.action_scale, instead of runner.actor.distribution_cfg.init_std for every joint;
    # 0.082 (e^-2.5) matches FastSAC's initial exploration (docs/recovery.md); null: rsl-rl's init_std
    init_std_joint_reach: Optional[float] = ranged(None, gt=0)
    # batch: rsl-rl's advantage standardisation over the whole rollout; per_episode_kind: over the
    # tracking and the recovery transitions separately (kfa's, for the recovery task; docs/recovery.md)
    advantage_normalization: str = "batch"
    # all: rsl-rl's actor observation statistics from every transition; tracking: from tracking
    # transitions only (fallen states do not move a tracking policy's inputs; docs/recovery.md)
    actor_normalizer_episodes: str = "all"
    init_from: Optional[str] = None  # warm start: a kfa rsl_ppo run folder or checkpoint (actor, critic, normalisers; fresh optimiser and iteration count)
    # a warm start's first learning rate: source, the one its source run's optimiser ended at (the adaptive
    # schedule's); preset, runner.algorithm.learning_rate (1e-3: a fresh Adam's first iteration at it moved the
    # baseline's 6/6 policy on the 969 clip to 1.10 s tracked, experiments/cpu_long/README.md)
    init_from_learning_rate: str = "source"
    runner: dict[str, Any] = ranged(factory=dict, paths=RUNNER_RANGES)


@register("algorithm", "rsl_ppo", params=Params)
def rsl_ppo(params: Params, ctx: Any) -> Any:
    """PPO through rsl-rl-lib's own OnPolicyRunner, with kfa's logger, run folder, budget and resume."""
    return deferred("kfa.plugins.algorithm._rsl_ppo:RslPpo")(params, ctx)  # torch loads only when the algorithm is used
