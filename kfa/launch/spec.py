"""The run spec: what :func:`kfa.launch.schema.validate_config` returns, one frozen and typed record of
a composed run config, checked once. Every consumer (the app, the run context and its envs, the
evaluation, ``kfa.eval``, the sweep pre-flight) reads it instead of parsing config nodes again."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import DictConfig

from kfa.env.events import DomainRandConfig, EventTerm
from kfa.env.recovery import RecoveryConfig
from kfa.env.tracking_env import EnvConfig
from kfa.evaluation.config import EvalConfig
from kfa.registry import Choice
from kfa.robot import RobotConfig

if TYPE_CHECKING:  # the schema module imports this one
    from kfa.launch.schema import ComputeConfig, MotionConfig


@dataclass(frozen=True)
class RunSpec:
    cfg: DictConfig  # the composed config itself (resolved_config.yaml; nodes a plugin reads, e.g. algo)
    seed: int
    run_name: str
    resume: Path | None
    compute: ComputeConfig
    robot: RobotConfig
    motion: MotionConfig
    env: EnvConfig
    eval: EvalConfig
    recovery: RecoveryConfig
    domain_rand: tuple[DomainRandConfig, list[EventTerm]]  # the config and its event terms ([]: none)
    reward: dict  # term-manager nodes, resolved (their terms were built once to check them)
    termination: dict
    observation: dict
    sampler: Choice
    init_state: Choice
    algo: Choice
    logger: str  # none | tensorboard | wandb
