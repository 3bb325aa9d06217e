"""FastSAC (holosoma's semantics, method.md §7) as kfa's own training loop, top to bottom.

One vectorised env step collects a transition per environment into the replay; after
``learning_starts`` steps every env step is followed by ``num_updates`` critic updates on fresh
batches and an actor update after every ``policy_frequency``-th critic update. The learner itself
(networks, losses, checkpoint state) is in ``kfa.fastsac``.

Budget: ``max_steps`` vectorised env steps (``max_steps · num_envs`` transitions), or
``max_time_s`` wall-clock seconds, whichever ends first. Checkpoints ``train/model_<step>.pt``
hold the actor, both critics and their targets, the three optimisers, log α, both normalisers,
the update counters and the RNG states; ``save_replay`` adds ``train/replay_<step>.pt``.

Warm start (``init_from``, ``kfa.fastsac.warm_start``): from a released ONNX the actor and its
observation normaliser are imported (the critics start fresh, so ``critic_warmup_updates`` lets
them learn before the actor moves); from a kfa checkpoint every network, both normalisers and α
are loaded; the optimisers, counters and replay start fresh either way.

C51 support: [``v_min``, ``v_max``], or with ``support_from_reward`` margin · (min(r, 0), max(r, 0)) /
(1 − γ) over the rewards collected before the first update. ``C51/target_mass_v_min``/``_v_max`` in
metrics.jsonl are the shares of target mass clipped at either end; above 5 % a one-line warning
(once per end and run) names the bound to move.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Optional

from kfa.errors import ParamError
from kfa.fastsac.config import LearnerConfig
from kfa.ranges import ranged
from kfa.registry import deferred, register

ALGORITHM = "fast_sac"


@dataclass
class Params(LearnerConfig):
    device: str = "cpu"
    max_steps: int = ranged(1000, ge=1)  # vectorised env steps (each adds num_envs transitions)
    num_envs: Optional[int] = ranged(None, ge=1)  # training environments (env.num_envs reads it; conf: compute.fast_sac.num_envs, else compute.num_envs)
    max_time_s: Optional[float] = ranged(None, gt=0, unit="s")  # wall-clock budget in s (null: none)
    save_every_s: Optional[float] = ranged(None, gt=0, unit="s")  # also a checkpoint once this long since the last (null: the step or iteration interval only)
    learning_starts: int = ranged(10, ge=0)  # env steps collected into the replay before the first update
    batch_size: int = ranged(8192, ge=1)  # transitions per update over all environments (batch_size // num_envs from each)
    num_updates: int = ranged(4, ge=1)  # critic updates per env step
    policy_frequency: int = ranged(2, ge=1)  # an actor update after every policy_frequency-th critic update
    buffer_size_per_env: int = ranged(1024, ge=1)  # replay capacity per environment (transitions)
    compile: bool = False  # torch.compile the update functions
    log_interval: int = ranged(50, ge=1)  # env steps between train/metrics.jsonl rows
    save_interval: int = ranged(1000, ge=1)  # env steps between checkpoints (and one at the end)
    save_replay: bool = False  # also write the replay buffer with each checkpoint (large; exact resume)
    support_from_reward: bool = False  # C51 support from the rewards before the first update, replacing v_min/v_max
    support_margin: float = ranged(1.5, ge=1)  # support_from_reward: margin · (min(r, 0), max(r, 0)) / (1 − γ)
    init_from: Optional[str] = None  # warm start: a kfa fast_sac run folder or checkpoint .pt, or a holosoma FastSAC .onnx
    init_log_std: Optional[float] = None  # an ONNX start's log σ (its log-σ head is not exported); null: the midpoint of [log_std_min, log_std_max]
    init_normalizer_update: bool = False  # false: imported actor-observation statistics stay frozen; true: they keep updating
    critic_warmup_updates: int = ranged(0, ge=0)  # the first N critic updates run with the actor and α frozen

    def __post_init__(self) -> None:  # single-field ranges are declared (kfa.ranges); these relate fields
        if self.v_min >= self.v_max:
            raise ParamError("v_min", f"must be < v_max ({self.v_max}), got {self.v_min}")
        if self.log_std_min >= self.log_std_max:
            raise ParamError("log_std_min", f"must be < log_std_max ({self.log_std_max}), got {self.log_std_min}")
        if len(self.betas) != 2:
            raise ParamError("betas", f"expected two values [beta1, beta2], got {list(self.betas)}")

    def learner_config(self) -> LearnerConfig:
        return LearnerConfig(**{f.name: getattr(self, f.name) for f in dataclasses.fields(LearnerConfig)})


@dataclass
class Compute:
    """``compute.fast_sac``: FastSAC's budget and sizes per compute profile (conf/algo/fast_sac.yaml reads
    them); checked by the run validation because the plugin declares it (``compute_node``)."""

    max_steps: int = ranged(1000, ge=1)
    num_envs: Optional[int] = ranged(None, ge=1)  # FastSAC's own environment count; absent: compute.num_envs
    batch_size: int = ranged(1024, ge=1)
    num_updates: int = ranged(1, ge=1)
    num_atoms: int = ranged(101, ge=2)
    gamma: float = ranged(0.99, ge=0, lt=1)  # the authors' tracking values; compute=cpu: 0.97 / 0.125
    tau: float = ranged(0.05, gt=0, le=1)
    actor_hidden_dims: list[int] = ranged(factory=lambda: [512, 256, 128], ge=1)
    critic_hidden_dims: list[int] = ranged(factory=lambda: [768, 384, 192], ge=1)
    amp: bool = False
    compile: bool = False
    log_interval: int = ranged(25, ge=1)
    save_interval: int = ranged(1000, ge=1)


@register("algorithm", ALGORITHM, params=Params)
def fast_sac(params: Params, ctx: Any) -> Any:
    """FastSAC with holosoma's semantics (C51 critics, squashed Gaussian actor), kfa's own training loop."""
    return deferred("kfa.plugins.algorithm._fast_sac:FastSac")(params, ctx)  # torch loads only when the algorithm is used


fast_sac.compute_node = ("fast_sac", Compute)  # what the run validation checks in compute
