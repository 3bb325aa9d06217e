"""What a run gives an algorithm plugin: its checked spec and config, robot, motion, run folder and env factories."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from kfa.env.reference import Reference
from kfa.env.tracking_env import TrackingEnv
from kfa.launch.spec import RunSpec
from kfa.motion.library import MotionLibrary
from kfa.training.reward_scale import RewardScaleProbe, report_writer


@dataclass
class RunContext:
    spec: RunSpec  # the checked run (kfa.launch.spec): what the core reads
    robot: Any
    motion: Any  # a Motion, or a MotionLibrary of several clips (kfa.motion.library)
    run_dir: Path
    progress: bool = True
    training_env: TrackingEnv | None = None  # the last full-size training env made (its sampler's final state)
    reward_scale: RewardScaleProbe | None = None  # the first training env's reward-scale probe
    _references: dict = field(default_factory=dict, repr=False)  # a library's reference stores, built once

    @property
    def library(self) -> MotionLibrary | None:
        """The motion library of a run over several clips, else None."""
        return self.motion if isinstance(self.motion, MotionLibrary) else None

    @property
    def cfg(self) -> DictConfig:
        """The composed config (``spec.cfg``): the nodes a plugin reads for itself, e.g. ``algo``."""
        return self.spec.cfg

    @property
    def seed(self) -> int:
        return self.spec.seed

    @property
    def resume(self) -> Path | None:
        """The run folder or checkpoint to continue from (``resume=``), or None."""
        return self.spec.resume

    def recovery_trial_env(self, num_envs: int) -> TrackingEnv:
        """An evaluation env for recovery trials (kfa.evaluation.recovery): no init-state noise, the
        recovery trials' seed offset, and the run's recovery config with tracking starts only, so a
        reset places exactly the fallen states it is given."""
        tracking_only = replace(self.spec.recovery, p_reference=1.0, fallen=None)
        return self.make_env(num_envs=num_envs, training=False, init_scale=0.0, seed_offset=20_000,
                             recovery=tracking_only)

    def make_env(self, num_envs: int | None = None, training: bool = True, init_scale: float | None = None,
                 seed_offset: int = 0, recovery: Any = None, final_obs: bool = False,
                 backend: str | None = None, clip: int | None = None) -> TrackingEnv:
        """A fresh TrackingEnv from the run's config. Evaluation uses ``training=False``: no
        observation noise, no domain randomisation (unless ``eval.domain_rand`` is true) and (with
        ``init_scale``) scaled init-state noise; ``recovery`` (a RecoveryConfig) replaces the run's
        (evaluation's tracking and recovery trials); ``final_obs`` adds the pre-reset observations to
        each step's info (off-policy learners). Training environments get the ``domain_rand`` events.
        Training environments get the training assist (``assist``), evaluation ones never.
        Evaluation environments always simulate on CPU MuJoCo (``env.backend`` applies to training;
        ``backend`` overrides it). ``clip``: an env on that clip of the run's library alone
        (evaluation per clip)."""
        spec = self.spec
        overrides: dict[str, Any] = {}
        if backend is not None or not training:
            overrides["backend"] = backend or "mujoco"
        if num_envs is not None:
            overrides["num_envs"] = int(num_envs)
        randomise = training or spec.eval.domain_rand
        env = TrackingEnv(self.robot, self.reference(clip), replace(spec.env, **overrides), spec.reward, spec.termination,
                          spec.observation, spec.sampler, spec.init_state, seed=self.seed + seed_offset,
                          training=training, recovery=recovery if recovery is not None else spec.recovery,
                          final_obs=final_obs, domain_rand=spec.domain_rand if randomise else None,
                          init_noise_scale=1.0 if init_scale is None else float(init_scale),
                          assist=spec.assist if training else None, clip_sampler=spec.clip_sampler)
        if training and num_envs is None:
            self.training_env = env
            self._probe_reward_scale(env)
        return env

    def reference(self, clip: int | None = None) -> Any:
        """What the env tracks: the run's motion itself (one clip), or a library's reference store
        (or one clip of it, as views), built once per run and shared by every env."""
        library = self.library
        if library is None:
            return self.motion
        if clip is not None and not 0 <= clip < library.num_clips:
            raise IndexError(f"clip {clip} of a library of {library.num_clips}")
        key = id(library)  # the robot's kinematics, not its gains, shape the reference
        if key not in self._references:
            dt = self.spec.env.physics_dt * self.spec.env.decimation
            self._references[key] = Reference.build_library(self.robot, library, dt)
        store = self._references[key]
        return store if clip is None else store.clip(clip)  # one clip: views of the store

    def _probe_reward_scale(self, env: TrackingEnv) -> None:
        """Measure the reward scale over the first iteration of the first training env made
        (kfa.training.reward_scale): ``reward_scale.md`` in the run folder and ``RewardScale/*`` in its log."""
        if self.reward_scale is not None or self.run_dir is None:
            return
        steps = int(self.spec.compute.num_steps_per_env)
        title = f"{self.spec.run_name} ({'resumed policy' if self.resume else 'initial policy'})"
        self.reward_scale = RewardScaleProbe(steps, env.dt, env.rewards.weights(), report_writer(self.run_dir, title))
        env.rewards.probe = self.reward_scale

    def finish_reward_scale(self) -> None:
        """Write the reward-scale report now if training ended before its first iteration did."""
        if self.reward_scale is not None:
            self.reward_scale.finish()
