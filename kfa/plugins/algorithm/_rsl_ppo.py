"""The implementation of the ``rsl_ppo`` algorithm plugin (``kfa/plugins/algorithm/rsl_ppo.py``:
its parameters and registration, importable without torch)."""

from __future__ import annotations

import contextlib
import copy
import logging
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict
from tqdm import tqdm

from kfa.errors import ConfigError
from kfa.plugins.algorithm.rsl_ppo import Params
from kfa.plugins.algorithm.rsl_progress import after_each_logged_iteration
from kfa.training_support import (INIT_FROM, WallClock, find_checkpoint, init_from_record, keep_checkpoint,
                                  learn_within_budget, log_writer_cfg, resolve_init_from, runner_from_checkpoint)

WARM_START = {"actor": True, "critic": True, "optimizer": False, "iteration": False}  # rsl-rl load_cfg of init_from


class RslPpo:
    trains = True

    def __init__(self, params: Params, ctx: Any) -> None:
        self.p = params
        self.ctx = ctx
        self.runner = None
        self.actor = None
        self.source = resolve_init_from(params.init_from) if params.init_from else None
        if self.source is not None and self.source[1] == "onnx":
            raise ConfigError(f"{INIT_FROM}: {self.source[0]}: rsl_ppo starts only from kfa rsl_ppo runs; an ONNX actor "
                              f"(holosoma's FastSAC: LayerNorm, SiLU, tanh-squashed, a state-dependent σ) has no "
                              f"rsl-rl MLPModel counterpart: use algo=fast_sac")

    def check_resume(self, path: Path) -> None:
        """Fail before anything is written if ``resume`` points at no checkpoint or at one whose
        networks do not match this config (layer sizes, observation groups)."""
        runner_from_checkpoint(self, path)

    @staticmethod
    def _load(runner, ckpt: Path, key: str = "resume", load_cfg: dict | None = None) -> None:
        try:
            runner.load(str(ckpt), load_cfg=load_cfg)
        except (RuntimeError, KeyError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{key}: {ckpt} does not match this config's networks or observations ({first})") from None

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

    def provenance_record(self) -> dict[str, Any]:
        """``init_from``: the checkpoint a warm start read (path, SHA-256)."""
        return init_from_record(self.source, self.p.init_from)

    def build_runner(self, env, log_dir: Path | None | str = "default") -> Any:
        from rsl_rl.runners import OnPolicyRunner

        import kfa
        from kfa.env.rsl_vecenv import RslVecEnv

        cfg = copy.deepcopy(self.p.runner)
        cfg["logger"] = log_writer_cfg(self.ctx)
        cfg["run_name"] = str(self.ctx.cfg.run_name)
        vec = RslVecEnv(env, device=self.p.device, cfg={"kfa": "see resolved_config.yaml"})
        log_dir = str(self.ctx.run_dir / "train") if log_dir == "default" else log_dir
        runner = OnPolicyRunner(vec, cfg, log_dir=log_dir, device=self.p.device)
        runner.add_git_repo_to_log(kfa.__file__)
        return runner

    def set_initial_std(self, runner, env) -> None:
        """The actor's std per joint: ``init_std_joint_reach`` × reach (rad) / action scale."""
        dist = runner.alg.actor.distribution
        std = self.p.init_std_joint_reach * self.ctx.robot.joint_reach / np.asarray(env.action_scale, dtype=float)
        param = dist.std_param if dist.std_type == "scalar" else dist.log_std_param
        value = torch.as_tensor(std, dtype=param.dtype, device=param.device)
        with torch.no_grad():
            param.copy_(value if dist.std_type == "scalar" else value.log())

    def train(self) -> dict[str, Any]:
        env = self.ctx.make_env(training=True)
        console = self.ctx.run_dir / "train" / "console.log"
        console.parent.mkdir(parents=True, exist_ok=True)
        log = open(console, "a")
        with contextlib.redirect_stdout(log):  # rsl-rl prints models and a block per iteration
            runner = self.build_runner(env)
            if self.ctx.resume is not None:
                self._load(runner, find_checkpoint(Path(self.ctx.resume)))
            elif self.source is not None:
                self._load(runner, self.source[0], INIT_FROM, WARM_START)
            elif self.p.init_std_joint_reach is not None:
                self.set_initial_std(runner, env)
        start = 0 if runner.current_learning_iteration is None else runner.current_learning_iteration + 1
        todo = max(0, self.p.max_iterations - start)
        if todo == 0 and self.ctx.resume is not None:  # nothing to train: keep the evaluated checkpoint
            ckpt = find_checkpoint(Path(self.ctx.resume))
            keep_checkpoint(ckpt, console.parent)
            log_msg = (f"resume: {ckpt} is at iteration {start - 1}, already at algo.max_iterations="
                       f"{self.p.max_iterations}; nothing to train, evaluating that checkpoint (copied to train/). "
                       f"Raise algo.max_iterations to train on; python -m kfa.eval evaluates without training.")
            logging.getLogger("kfa").warning(log_msg)
        bar = tqdm(total=self.p.max_iterations, initial=start, desc="train (PPO)", disable=not self.ctx.progress,
                   unit="it", dynamic_ncols=True)

        every = max(1, self.p.max_iterations // 20)  # progress records when there is no progress bar
        t_start = time.monotonic()
        clock = WallClock(self.p.max_time_s)
        ran = {"last": start - 1}

        def on_logged(it: int, row: dict[str, float], loss: dict[str, float]) -> None:
            reward = row.get("Training/mean_reward", float("nan"))
            ep_len = row.get("Training/mean_episode_length", float("nan"))
            bar.set_postfix(reward=f"{reward:.2f}", ep_len=f"{ep_len:.0f}")
            bar.update(1)
            if not self.ctx.progress and ((it + 1) % every == 0 or it + 1 == self.p.max_iterations):
                logging.getLogger("kfa").info("train: iteration %d/%d, mean reward %.2f, episode length %.0f steps, "
                                              "%.0f s", it + 1, self.p.max_iterations, reward, ep_len,
                                              time.monotonic() - t_start)
            ran["last"] = it

        unhook = after_each_logged_iteration(runner, on_logged)
        try:
            with contextlib.redirect_stdout(log):
                stopped = (learn_within_budget(runner, todo, start == 0, lambda it: clock.spent)
                           if todo > 0 else None)
            if stopped is not None:
                logging.getLogger("kfa").info("train: algo.max_time_s=%g s spent after iteration %d of %d; "
                                              "stopped there (checkpoint model_%d.pt)", self.p.max_time_s,
                                              stopped + 1, self.p.max_iterations, stopped)
        finally:
            unhook()
            bar.close()
            log.close()
            env.close()
        self.runner = runner
        self.actor = runner.get_inference_policy(device="cpu")
        iterations = ran["last"] + 1
        return {"iterations": iterations, "resumed_from": start if self.ctx.resume else None,
                "total_env_steps": int(iterations * self.p.runner["num_steps_per_env"] * env.num_envs),
                "train_time_s": round(clock.elapsed, 1), **self.provenance_record()}

    def load_checkpoint(self, path: Path) -> dict[str, Any]:
        """Prepare ``policy()`` from a checkpoint (file or run folder) without training (``kfa.eval``)."""
        ckpt, self.runner = runner_from_checkpoint(self, path)
        self.actor = self.runner.get_inference_policy(device="cpu")
        return {"checkpoint": str(ckpt), "iteration": self.runner.current_learning_iteration}

    def policy(self):
        if self.actor is None:
            raise RuntimeError("rsl_ppo.policy() called before train()")
        actor = self.actor

        def act(env) -> np.ndarray:
            obs = TensorDict({k: torch.as_tensor(v) for k, v in env.obs.items()}, batch_size=[env.num_envs])
            with torch.inference_mode():
                return actor(obs).cpu().numpy().astype(np.float64)

        return act

    def onnx_module(self) -> torch.nn.Module:
        """rsl-rl's own ONNX export module of the trained actor (``MLPModel.as_onnx``: observation
        normaliser, MLP, deterministic output): raw ``policy`` observation (B, D) float32 → actions
        (B, J), env action units."""
        if self.runner is None:
            raise RuntimeError("rsl_ppo.onnx_module() called before train()")
        actor = self.runner.alg.get_policy()
        groups = list(getattr(actor, "obs_groups", []))
        if groups != ["policy"]:
            raise ConfigError(f"algo.runner.obs_groups.actor: policy.onnx takes observation group 'policy' alone, "
                              f"the actor reads {groups}")
        return actor.as_onnx().to("cpu").eval()
