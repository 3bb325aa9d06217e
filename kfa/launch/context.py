"""What a run gives an algorithm plugin: config, robot, motion, run folder and env factories."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from kfa.env.tracking_env import TrackingEnv, env_config
from kfa.training.reward_scale import RewardScaleProbe, report_writer


@dataclass
class RunContext:
    cfg: DictConfig
    robot: Any
    motion: Any
    run_dir: Path
    seed: int
    resume: Path | None = None
    progress: bool = True
    training_env: TrackingEnv | None = None  # the last full-size training env made (its sampler's final state)
    reward_scale: RewardScaleProbe | None = None  # the first training env's reward-scale probe

    def make_env(self, num_envs: int | None = None, training: bool = True, init_scale: float | None = None,
                 seed_offset: int = 0, recovery: Any = None, final_obs: bool = False,
                 backend: str | None = None) -> TrackingEnv:
        """A fresh TrackingEnv from the run's config. Evaluation uses ``training=False``: no
        observation noise, no domain randomisation (unless ``eval.domain_rand`` is true) and (with
        ``init_scale``) scaled init-state noise; ``recovery`` replaces the run's ``recovery`` node
        (evaluation's tracking and recovery trials); ``final_obs`` adds the pre-reset observations to
        each step's info (off-policy learners). Training environments get the ``domain_rand`` events.
        Evaluation environments always simulate on CPU MuJoCo (``env.backend`` applies to training;
        ``backend`` overrides it)."""
        cfg = self.cfg
        overrides: dict[str, Any] = {}
        if backend is not None or not training:
            overrides["backend"] = backend or "mujoco"
        if num_envs is not None:
            overrides["num_envs"] = int(num_envs)
        randomise = training or bool(OmegaConf.select(cfg, "eval.domain_rand", default=False))
        env = TrackingEnv(self.robot, self.motion, env_config(cfg.env, **overrides), cfg.reward, cfg.termination,
                          cfg.observation, cfg.sampler, cfg.init_state, seed=self.seed + seed_offset, training=training,
                          recovery=recovery if recovery is not None else cfg.recovery, final_obs=final_obs,
                          domain_rand=cfg.get("domain_rand") if randomise else None,
                          init_noise_scale=1.0 if init_scale is None else float(init_scale))
        if training and num_envs is None:
            self.training_env = env
            self._probe_reward_scale(env)
        return env

    def _probe_reward_scale(self, env: TrackingEnv) -> None:
        """Measure the reward scale over the first iteration of the first training env made
        (kfa.training.reward_scale): ``reward_scale.md`` in the run folder and ``RewardScale/*`` in its log."""
        if self.reward_scale is not None or self.run_dir is None:
            return
        steps = int(OmegaConf.select(self.cfg, "compute.num_steps_per_env", default=24) or 24)
        title = f"{self.cfg.get('run_name', 'kfa')} ({'resumed policy' if self.resume else 'initial policy'})"
        self.reward_scale = RewardScaleProbe(steps, env.dt, env.rewards.weights(), report_writer(self.run_dir, title))
        env.rewards.probe = self.reward_scale

    def finish_reward_scale(self) -> None:
        """Write the reward-scale report now if training ended before its first iteration did."""
        if self.reward_scale is not None:
            self.reward_scale.finish()
