"""The implementation of the ``rsl_ppo`` algorithm plugin (``kfa/plugins/algorithm/rsl_ppo.py``:
its parameters and registration, importable without torch): rsl-rl's OnPolicyRunner on the shared
base, with kfa's warm start (``init_from``) and per-joint initial std."""

from __future__ import annotations

import contextlib
import os
from typing import Any

import numpy as np
import torch

from kfa.errors import ConfigError
from kfa.plugins.algorithm._rsl_base import RslAlgorithm
from kfa.plugins.algorithm.rsl_ppo import (
    ACTOR_NORMALIZER_EPISODES,
    ADVANTAGE_NORMALIZATION,
    INIT_FROM_LEARNING_RATE,
    Params,
)
from kfa.training.checkpoints import INIT_FROM, init_from_record, resolve_init_from

PER_KIND_PPO = "kfa.plugins.algorithm._per_kind_ppo:PerKindPPO"
WARM_START = {"actor": True, "critic": True, "optimizer": False, "iteration": False}  # rsl-rl load_cfg of init_from


class RslPpo(RslAlgorithm):
    name = "rsl_ppo"
    label = "PPO"
    runner_class = "OnPolicyRunner"

    def __init__(self, params: Params, ctx: Any) -> None:
        super().__init__(params, ctx)
        check_episode_kind_options(params)
        self.source = resolve_init_from(params.init_from) if params.init_from else None
        self._first_lr: float | None = None
        if self.source is not None and self.source[1] == "onnx":
            raise ConfigError(f"{INIT_FROM}: {self.source[0]}: rsl_ppo starts only from kfa rsl_ppo runs; an ONNX actor "
                              f"(holosoma's FastSAC: LayerNorm, SiLU, tanh-squashed, a state-dependent σ) has no "
                              f"rsl-rl MLPModel counterpart: use algo=fast_sac")

    def runner_cfg(self, env) -> dict[str, Any]:
        """rsl-rl's train_cfg; ``advantage_normalization=per_episode_kind`` or
        ``actor_normalizer_episodes=tracking`` swap in kfa's PerKindPPO."""
        cfg = super().runner_cfg(env)
        per_kind = self.p.advantage_normalization == "per_episode_kind"
        if per_kind or self.p.actor_normalizer_episodes != "all":
            cfg["algorithm"].update(class_name=PER_KIND_PPO, per_kind_advantages=per_kind,
                                    actor_normalizer_episodes=self.p.actor_normalizer_episodes)
        return cfg

    def check_init_from(self) -> None:
        """Fail before anything is written if ``algo.init_from`` does not fit these networks."""
        if self.source is None or self.ctx.resume is not None:
            return
        env = self.ctx.make_env(num_envs=1, training=True)
        try:
            with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
                self._load(self.build_runner(env, log_dir=None), self.source[0], INIT_FROM, WARM_START)
        finally:
            env.close()
        self.first_learning_rate()  # a source without optimiser state: one line now, not after the run began

    def provenance_record(self) -> dict[str, Any]:
        """``init_from``: the checkpoint a warm start read (path, SHA-256) and its first learning rate."""
        if self.source is None:
            return init_from_record(None, None)
        return init_from_record(self.source, self.p.init_from, learning_rate=self.p.init_from_learning_rate,
                                first_learning_rate=self.first_learning_rate())

    def first_learning_rate(self) -> float:
        """A warm start's first learning rate (``init_from_learning_rate``), read from the source once."""
        if self._first_lr is None:
            self._first_lr = self._read_first_learning_rate()
        return self._first_lr

    def _read_first_learning_rate(self) -> float:
        if self.p.init_from_learning_rate == "preset":
            return float((self.p.runner.get("algorithm") or {}).get("learning_rate", 1e-3))
        ckpt = torch.load(self.source[0], map_location="cpu", weights_only=False)
        groups = (ckpt.get("optimizer_state_dict") or {}).get("param_groups") or []
        if not groups:
            raise ConfigError(f"{INIT_FROM}: {self.source[0]} holds no optimiser state to take the learning rate "
                              f"from; set algo.init_from_learning_rate=preset")
        return float(groups[0]["lr"])

    def before_training(self, runner: Any, env: Any) -> None:
        """A warm start's actor and critic (and its first learning rate), else the per-joint initial
        std when configured."""
        if self.source is not None:
            self._load(runner, self.source[0], INIT_FROM, WARM_START)
            lr = self.first_learning_rate()
            runner.alg.learning_rate = lr
            for group in runner.alg.optimizer.param_groups:
                group["lr"] = lr
        elif self.p.init_std_joint_reach is not None:
            self.set_initial_std(runner, env)

    def set_initial_std(self, runner, env) -> None:
        """The actor's std per joint: ``init_std_joint_reach`` × reach (rad) / action scale."""
        dist = runner.alg.actor.distribution
        std = self.p.init_std_joint_reach * self.ctx.robot.joint_reach / np.asarray(env.action_scale, dtype=float)
        param = dist.std_param if dist.std_type == "scalar" else dist.log_std_param
        value = torch.as_tensor(std, dtype=param.dtype, device=param.device)
        with torch.no_grad():
            param.copy_(value if dist.std_type == "scalar" else value.log())

    def train_record(self, runner: Any, env: Any) -> dict[str, Any]:
        return self.provenance_record()


def check_episode_kind_options(p: Params) -> None:
    """One line for an unknown ``algo.advantage_normalization`` or ``actor_normalizer_episodes``,
    or for one that rsl-rl's settings contradict."""
    if p.advantage_normalization not in ADVANTAGE_NORMALIZATION:
        raise ConfigError(f"algo.advantage_normalization: expected one of {list(ADVANTAGE_NORMALIZATION)}, "
                          f"got {p.advantage_normalization!r}")
    if p.init_from_learning_rate not in INIT_FROM_LEARNING_RATE:
        raise ConfigError(f"algo.init_from_learning_rate: expected one of {list(INIT_FROM_LEARNING_RATE)}, "
                          f"got {p.init_from_learning_rate!r}")
    if p.actor_normalizer_episodes not in ACTOR_NORMALIZER_EPISODES:
        raise ConfigError(f"algo.actor_normalizer_episodes: expected one of {list(ACTOR_NORMALIZER_EPISODES)}, "
                          f"got {p.actor_normalizer_episodes!r}")
    alg = (p.runner or {}).get("algorithm") or {}
    for key, value, default in (("advantage_normalization", p.advantage_normalization, "batch"),
                                ("actor_normalizer_episodes", p.actor_normalizer_episodes, "all")):
        if value != default and alg.get("class_name", "PPO") != "PPO":
            raise ConfigError(f"algo.{key}={value} replaces rsl-rl's PPO; "
                              f"algo.runner.algorithm.class_name is {alg.get('class_name')!r}")
    if p.advantage_normalization == "per_episode_kind":
        if alg.get("normalize_advantage_per_mini_batch"):
            raise ConfigError("algo.advantage_normalization=per_episode_kind standardises whole rollouts: "
                              "set algo.runner.algorithm.normalize_advantage_per_mini_batch=false")
