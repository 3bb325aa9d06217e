"""PPO through rsl-rl-lib's own ``OnPolicyRunner`` (no copy of PPO). ``runner`` is rsl-rl's
train_cfg; kfa adds the logger, the run folder and resumption."""

from __future__ import annotations

import contextlib
import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from tqdm import tqdm

from kfa.errors import ConfigError
from kfa.registry import register


@dataclass
class Params:
    max_iterations: int = 100
    device: str = "cpu"
    runner: dict[str, Any] = field(default_factory=dict)


def find_checkpoint(path: Path) -> Path:
    """A checkpoint file, or the newest ``model_<it>.pt`` of a run folder (or its ``train/``)."""
    if path.is_file():
        return path
    for d in (path / "train", path):
        ckpts = sorted(d.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1])) if d.is_dir() else []
        if ckpts:
            return ckpts[-1]
    raise ConfigError(f"resume: no checkpoint file or run folder with model_*.pt at {path}")


@register("algorithm", "rsl_ppo", params=Params)
class RslPpo:
    trains = True

    def __init__(self, params: Params, ctx: Any) -> None:
        self.p = params
        self.ctx = ctx
        self.runner = None
        self.actor = None

    def _logger_cfg(self) -> dict[str, Any]:
        from omegaconf import OmegaConf

        lg = OmegaConf.to_container(self.ctx.cfg.logger, resolve=True)
        name = lg.pop("name")
        if name == "none":
            return {"class_name": "kfa.log_writers:JsonlLogWriter"}
        if name == "wandb":
            return {"class_name": "kfa.log_writers:WandbLogWriter", "run_name": self.ctx.cfg.run_name,
                    "run_dir": str(self.ctx.run_dir), "config": OmegaConf.to_container(self.ctx.cfg, resolve=True), **lg}
        raise ConfigError(f"logger.name: unknown logger {name!r}; known: ['none', 'wandb']")

    def build_runner(self, env) -> Any:
        from rsl_rl.runners import OnPolicyRunner

        import kfa
        from kfa.env.rsl_vecenv import RslVecEnv

        cfg = copy.deepcopy(self.p.runner)
        cfg["logger"] = self._logger_cfg()
        cfg["run_name"] = str(self.ctx.cfg.run_name)
        vec = RslVecEnv(env, device=self.p.device, cfg={"kfa": "see resolved_config.yaml"})
        runner = OnPolicyRunner(vec, cfg, log_dir=str(self.ctx.run_dir / "train"), device=self.p.device)
        runner.add_git_repo_to_log(kfa.__file__)
        return runner

    def train(self) -> dict[str, Any]:
        env = self.ctx.make_env(training=True)
        console = self.ctx.run_dir / "train" / "console.log"
        console.parent.mkdir(parents=True, exist_ok=True)
        log = open(console, "a")
        with contextlib.redirect_stdout(log):  # rsl-rl prints models and a block per iteration
            runner = self.build_runner(env)
            if self.ctx.resume is not None:
                runner.load(str(find_checkpoint(Path(self.ctx.resume))))
        start = 0 if runner.current_learning_iteration is None else runner.current_learning_iteration + 1
        todo = max(0, self.p.max_iterations - start)
        bar = tqdm(total=self.p.max_iterations, initial=start, desc="train (PPO)", disable=not self.ctx.progress,
                   unit="it", dynamic_ncols=True)

        def on_iteration(r, it, loss, stats) -> None:
            latest = getattr(r.logger.writer, "latest", {}) or {}
            bar.set_postfix(reward=f"{latest.get('Training/mean_reward', float('nan')):.2f}",
                            ep_len=f"{latest.get('Training/mean_episode_length', float('nan')):.0f}")
            bar.update(1)

        runner.iteration_callbacks.append(on_iteration)
        try:
            with contextlib.redirect_stdout(log):
                if todo > 0:
                    runner.learn(num_learning_iterations=todo, init_at_random_ep_len=start == 0)
        finally:
            bar.close()
            log.close()
            env.close()
        self.runner = runner
        self.actor = runner.get_inference_policy(device="cpu")
        return {"iterations": self.p.max_iterations, "resumed_from": start if self.ctx.resume else None,
                "total_env_steps": int(self.p.max_iterations * self.p.runner["num_steps_per_env"] * env.num_envs)}

    def policy(self):
        if self.actor is None:
            raise RuntimeError("rsl_ppo.policy() called before train()")
        actor = self.actor

        def act(env) -> np.ndarray:
            obs = TensorDict({k: torch.as_tensor(v) for k, v in env.obs.items()}, batch_size=[env.num_envs])
            with torch.inference_mode():
                return actor(obs).cpu().numpy().astype(np.float64)

        return act
