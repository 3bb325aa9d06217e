"""The run spec: what :func:`kfa.launch.schema.validate_config` returns, one frozen and typed record of
a composed run config, checked once, and the two core config nodes (motion, compute) that have no
module of their own below it. Every consumer (the app, the run context and its envs, the
evaluation, ``kfa.eval``, the sweep pre-flight) reads it instead of parsing config nodes again."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from omegaconf import DictConfig

from kfa.env.events import DomainRandConfig, EventTerm
from kfa.env.recovery import RecoveryConfig
from kfa.env.terms import Term
from kfa.env.tracking_env import EnvConfig
from kfa.evaluation.config import EvalConfig
from kfa.ranges import ranged
from kfa.registry import Choice
from kfa.robot import RobotConfig


@dataclass
class MotionConfig:
    path: Optional[str] = None  # None: kfa's shipped default motion
    format: str = "auto"
    # seconds from the robot's default standing pose to the clip's first frame, and from its last
    # frame back (holosoma's motion command, 2.0 s each for the authors; kfa.motion.padding)
    prepend_default_pose_s: float = ranged(0.0, ge=0, unit="s")
    append_default_pose_s: float = ranged(0.0, ge=0, unit="s")
    # a folder or manifest of clips (kfa.motion.library): keep the clips with any of these tags,
    # and skip unreadable clips (warned) instead of refusing the run
    tags: list[str] = field(default_factory=list)
    skip_bad: bool = False


@dataclass
class ComputeConfig:
    device: str = "cpu"
    backend: str = "mujoco"  # env.backend: mujoco | mujoco_warp | auto
    num_envs: int = ranged(64, ge=1)
    sim_threads: int = ranged(2, ge=1)
    torch_threads: int = ranged(2, ge=1)
    iterations: int = ranged(100, ge=1)
    num_steps_per_env: int = ranged(24, ge=1)
    save_interval: int = ranged(50, ge=1)
    save_every_s: Optional[float] = ranged(None, gt=0, unit="s")  # algo.save_every_s: wall-clock checkpoints (cpu_long: 600)
    actor_hidden_dims: list[int] = ranged(factory=lambda: [256, 128, 64], ge=1)
    critic_hidden_dims: list[int] = ranged(factory=lambda: [256, 128, 64], ge=1)
    init_std: float = ranged(0.5, gt=0)
    eval_trials: int = ranged(6, ge=1)
    eval_recovery_trials: int = ranged(8, ge=0)
    eval_recovery_time_s: float = ranged(10.0, gt=0, unit="s")
    eval_video: bool = True  # eval.video: the GIFs of trial 0 and the first recovery trial
    eval_video_frames: int = ranged(150, ge=2)  # eval.video_frames: most frames per GIF
    grsi_states: int = ranged(1024, ge=1)  # states of the cached GRSI set of fallen starts (init_state=grsi)
    fast_sac: Any = None  # FastSAC's budget and sizes (its plugin declares and checks them: compute_node)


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
    recovery: RecoveryConfig  # checked (kfa.env.recovery.recovery_config): ``fallen`` is its Choice or None
    domain_rand: tuple[DomainRandConfig, list[EventTerm]]  # the config and its event terms ([]: none)
    reward: tuple[Term, ...]  # the built and checked terms (kfa.env.terms.build_terms)
    termination: tuple[Term, ...]
    observation: dict[str, tuple[Term, ...]]  # group → its terms (kfa.env.terms.build_groups)
    sampler: Choice
    init_state: Choice
    algo: Choice
    assist: Choice | None  # the training assist (kfa.env.assist), None: none
    clip_sampler: Choice  # which library clip an episode starts on (one clip: no effect)
    logger: str  # none | tensorboard | wandb
